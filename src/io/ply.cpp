#include "io/ply.h"

#include <algorithm>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <fmt/format.h>

#include "io/atomic_file.h"
#include "io/ply_types.h"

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

namespace {

struct PlyProperty {
  PlyType type = PlyType::Unknown;
  std::size_t offset = 0;  ///< within a row
};

/// One value of a row into its column: floats as float, integers as uint32 (signed ones wrap, as
/// a cast of the int32 would).
void decode(const PlyProperty& p, const char* at, PlyColumn& c, std::size_t i) {
  const double v = plyScalar(p.type, at);
  if (plyTypeIsFloat(p.type)) c.values[i] = float(v);
  else c.ids[i] = std::uint32_t(std::int64_t(v));
}

}  // namespace

Result<ParticleFrame> readPly(const std::string& path) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) return Error{fmt::format("{}: a directory, not a PLY file", path)};
  std::ifstream in(path, std::ios::binary);
  if (!in) return Error{fmt::format("{}: cannot open PLY file", path)};
  std::string line;
  std::getline(in, line);
  if (line != "ply") return Error{fmt::format("{}: not a PLY file", path)};
  ParticleFrame f;
  std::vector<PlyProperty> props;
  std::size_t stride = 0;
  bool binaryLE = false, inVertex = false, vertexSeen = false, ended = false;
  while (std::getline(in, line)) {
    std::istringstream ls(line);
    std::string word;
    ls >> word;
    if (word == "end_header") {
      ended = true;
      break;
    }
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
      if (!(ls >> name >> n)) return Error{fmt::format("{}: bad element line \"{}\"", path, line)};
      inVertex = name == "vertex";
      // Rows of the elements before it would come first in the data, with sizes this reader skips.
      if (!vertexSeen && !inVertex) return Error{fmt::format("{}: the vertex element must come first", path)};
      if (inVertex && vertexSeen) return Error{fmt::format("{}: two vertex elements", path)};
      if (inVertex) f.count = n;
      vertexSeen = vertexSeen || inVertex;
    } else if (word == "property" && inVertex) {
      std::string type, name;
      ls >> type >> name;
      if (type == "list") return Error{fmt::format("{}: list properties are not supported", path)};
      const PlyType t = plyTypeOf(type);
      if (t == PlyType::Unknown)
        return Error{fmt::format("{}: property \"{}\" has an unknown type \"{}\"", path, name, type)};
      props.push_back({t, stride});
      stride += plyTypeBytes(t);
      f.columns.push_back({name, !plyTypeIsFloat(t), {}, {}});
    }
  }
  if (!ended) return Error{fmt::format("{}: the header has no end_header", path)};
  if (!binaryLE) return Error{fmt::format("{}: only binary_little_endian PLY is supported", path)};
  // The rows the header declares must be in the file before anything is allocated for them.
  const std::streamoff dataStart = in.tellg();
  in.seekg(0, std::ios::end);
  const std::streamoff fileEnd = in.tellg();
  in.seekg(dataStart);
  const std::size_t available = fileEnd > dataStart ? std::size_t(fileEnd - dataStart) : 0;
  if (stride > 0 && f.count > available / stride)
    return Error{fmt::format("{}: truncated data: the header declares {} vertices of {} bytes, the file holds {} bytes "
                             "after its header", path, f.count, stride, available)};
  if (stride == 0 && f.count > 0) return Error{fmt::format("{}: vertices without properties", path)};
  for (PlyColumn& c : f.columns) (c.integer ? c.ids.resize(f.count) : c.values.resize(f.count));
  constexpr std::size_t kRows = 16384;
  std::vector<char> block;
  for (std::size_t from = 0; from < f.count; from += kRows) {
    const std::size_t rows = std::min(kRows, f.count - from);
    block.resize(rows * stride);
    if (!in.read(block.data(), std::streamsize(block.size())))
      return Error{fmt::format("{}: truncated data at vertex {}", path, from)};
    for (std::size_t r = 0; r < rows; ++r)
      for (std::size_t k = 0; k < props.size(); ++k)
        decode(props[k], block.data() + r * stride + props[k].offset, f.columns[k], from + r);
  }
  return f;
}

template ParticleFrame frameFromParticles(const ParticleSet<2>&);
template ParticleFrame frameFromParticles(const ParticleSet<3>&);

}  // namespace molten
