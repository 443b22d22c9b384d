#include "io/ply.h"

#include <algorithm>
#include <cstring>
#include <fstream>
#include <sstream>

#include <fmt/format.h>

#include "io/atomic_file.h"

namespace molten {

const PlyColumn* ParticleFrame::column(const std::string& name) const {
  for (const PlyColumn& c : columns)
    if (c.name == name) return &c;
  return nullptr;
}

template <int D>
ParticleFrame frameFromParticles(const ParticleSet<D>& particles) {
  ParticleFrame f;
  f.count = particles.size();
  const char* posNames[3] = {"x", "y", "z"};
  const char* velNames[3] = {"vx", "vy", "vz"};
  for (int pass = 0; pass < 2; ++pass)
    for (int k = 0; k < 3; ++k) {
      PlyColumn c{pass == 0 ? posNames[k] : velNames[k], false, std::vector<float>(f.count, 0.0f), {}};
      if (k < D) {
        const auto src = pass == 0 ? particles.positions() : particles.velocities();
        for (std::size_t i = 0; i < f.count; ++i) c.values[i] = float(src[i][k]);
      }
      f.columns.push_back(std::move(c));
    }
  f.columns.push_back({"age", false, {particles.ages().begin(), particles.ages().end()}, {}});
  f.columns.push_back({"id", true, {}, {particles.ids().begin(), particles.ids().end()}});
  for (const Attribute& a : particles.attributes()) f.columns.push_back({a.name, false, a.values, {}});
  return f;
}

namespace {
std::string plyHeader(const ParticleFrame& frame) {
  std::string out = "ply\nformat binary_little_endian 1.0\ncomment molten particle cache\n";
  for (const std::string& c : frame.comments) out += "comment " + c + "\n";
  out += fmt::format("element vertex {}\n", frame.count);
  for (const PlyColumn& c : frame.columns) out += fmt::format("property {} {}\n", c.integer ? "uint" : "float", c.name);
  out += "end_header\n";
  return out;
}
}  // namespace

// The rows are interleaved from the frame's columns a block at a time, straight into the file: a
// frame's encoding is never held whole beside its columns.
Status writePly(const std::string& path, const ParticleFrame& frame) {
  constexpr std::size_t kRows = 16384;
  return writeFileAtomic(path, [&](FileWriter& file) {
    file.write(plyHeader(frame));
    std::string block;
    for (std::size_t from = 0; from < frame.count; from += kRows) {
      const std::size_t rows = std::min(kRows, frame.count - from);
      block.resize(rows * frame.columns.size() * 4);
      char* p = block.data();
      for (std::size_t i = from; i < from + rows; ++i)
        for (const PlyColumn& c : frame.columns) {
          // x86-64 and aarch64 are little-endian, as the format line says.
          if (c.integer) std::memcpy(p, &c.ids[i], 4);
          else std::memcpy(p, &c.values[i], 4);
          p += 4;
        }
      file.write(block);
    }
  });
}

Result<ParticleFrame> readPly(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return Error{fmt::format("{}: cannot open PLY file", path)};
  std::string line;
  std::getline(in, line);
  if (line != "ply") return Error{fmt::format("{}: not a PLY file", path)};
  ParticleFrame f;
  struct Prop { std::string type; std::size_t column; };
  std::vector<Prop> props;
  bool binaryLE = false, inVertex = false;
  while (std::getline(in, line)) {
    std::istringstream ls(line);
    std::string word;
    ls >> word;
    if (word == "end_header") break;
    if (word == "format") {
      std::string fmtName;
      ls >> fmtName;
      binaryLE = fmtName == "binary_little_endian";
    } else if (word == "comment") {
      std::string rest;
      std::getline(ls, rest);
      if (!rest.empty() && rest[0] == ' ') rest.erase(0, 1);
      f.comments.push_back(rest);
    } else if (word == "element") {
      std::string name;
      std::size_t n = 0;
      ls >> name >> n;
      inVertex = name == "vertex";
      if (inVertex) f.count = n;
    } else if (word == "property" && inVertex) {
      std::string type, name;
      ls >> type >> name;
      if (type == "list") return Error{fmt::format("{}: list properties are not supported", path)};
      const bool integer = type == "uint" || type == "int" || type == "uchar" || type == "uint32" || type == "int32";
      props.push_back({type, f.columns.size()});
      f.columns.push_back({name, integer, {}, {}});
    }
  }
  if (!binaryLE) return Error{fmt::format("{}: only binary_little_endian PLY is supported", path)};
  for (PlyColumn& c : f.columns) (c.integer ? c.ids.resize(f.count) : c.values.resize(f.count));
  for (std::size_t i = 0; i < f.count; ++i)
    for (const Prop& p : props) {
      PlyColumn& c = f.columns[p.column];
      char buf[8];
      const std::size_t bytes = (p.type == "double" || p.type == "float64") ? 8 : (p.type == "uchar" ? 1 : 4);
      if (!in.read(buf, long(bytes))) return Error{fmt::format("{}: truncated data at vertex {}", path, i)};
      if (p.type == "float" || p.type == "float32") std::memcpy(&c.values[i], buf, 4);
      else if (bytes == 8) { double d; std::memcpy(&d, buf, 8); c.values[i] = float(d); }
      else if (p.type == "uchar") c.ids[i] = std::uint8_t(buf[0]);
      else std::memcpy(&c.ids[i], buf, 4);
    }
  return f;
}

template ParticleFrame frameFromParticles(const ParticleSet<2>&);
template ParticleFrame frameFromParticles(const ParticleSet<3>&);

}  // namespace molten
