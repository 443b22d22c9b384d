// Reading PLY triangle meshes (mesh colliders); writing surfaces is in mesh_ply.cpp.
#include "io/mesh_ply.h"

#include <bit>
#include <cstring>
#include <fstream>
#include <sstream>
#include <vector>

#include <fmt/format.h>

#include "io/ply_types.h"

namespace molten {
namespace {

static_assert(std::endian::native == std::endian::little, "binary PLY reading assumes a little-endian host");

struct PlyProperty {
  std::string name, type, countType;  ///< countType non-empty: a list
};
struct PlyElement {
  std::string name;
  std::size_t count = 0;
  std::vector<PlyProperty> properties;
};
struct PlyHeader {
  bool binary = false;
  std::vector<PlyElement> elements;
};

std::size_t typeSize(const std::string& t) { return plyTypeBytes(plyTypeOf(t)); }

Result<PlyHeader> readHeader(std::istream& in, const std::string& file) {
  PlyHeader h;
  std::string line;
  if (!std::getline(in, line) || line.substr(0, 3) != "ply") return Error{fmt::format("{}:1: not a PLY file", file)};
  for (int number = 2; std::getline(in, line); ++number) {
    if (!line.empty() && line.back() == '\r') line.pop_back();
    std::istringstream f(line);
    std::string word;
    f >> word;
    const std::string where = fmt::format("{}:{}", file, number);
    if (word == "end_header") return h;
    if (word == "comment" || word == "obj_info" || word.empty()) continue;
    if (word == "format") {
      std::string kind;
      f >> kind;
      if (kind != "ascii" && kind != "binary_little_endian")
        return Error{fmt::format("{}: unsupported PLY format '{}' (ascii or binary_little_endian)", where, kind)};
      h.binary = kind != "ascii";
    } else if (word == "element") {
      PlyElement e;
      if (!(f >> e.name >> e.count)) return Error{fmt::format("{}: malformed element line", where)};
      h.elements.push_back(e);
    } else if (word == "property" && !h.elements.empty()) {
      PlyProperty p;
      f >> p.type;
      if (p.type == "list") f >> p.countType >> p.type;
      f >> p.name;
      if (!f || typeSize(p.type) == 0 || (!p.countType.empty() && typeSize(p.countType) == 0))
        return Error{fmt::format("{}: malformed property line", where)};
      h.elements.back().properties.push_back(p);
    } else {
      return Error{fmt::format("{}: unexpected header line '{}'", where, line)};
    }
  }
  return Error{fmt::format("{}: PLY header has no end_header", file)};
}

/// Reads one scalar of type t (binary: little-endian bytes; ascii: a number token).
bool readValue(std::istream& in, bool binary, const std::string& t, double& out) {
  if (!binary) return bool(in >> out);
  char b[8];
  const PlyType type = plyTypeOf(t);
  if (!in.read(b, std::streamsize(plyTypeBytes(type)))) return false;
  out = plyScalar(type, b);
  return std::isfinite(out) || plyTypeIsFloat(type);
}

/// One element record: scalar values by property, and the last list (face indices).
bool readRecord(std::istream& in, bool binary, const PlyElement& e, std::vector<double>& scalars,
                std::vector<double>& list) {
  scalars.assign(e.properties.size(), 0.0);
  for (std::size_t p = 0; p < e.properties.size(); ++p) {
    const PlyProperty& prop = e.properties[p];
    if (prop.countType.empty()) {
      if (!readValue(in, binary, prop.type, scalars[p])) return false;
      continue;
    }
    double count = 0.0;
    if (!readValue(in, binary, prop.countType, count) || count < 0 || count > 1e6) return false;
    list.assign(std::size_t(count), 0.0);
    for (double& v : list)
      if (!readValue(in, binary, prop.type, v)) return false;
  }
  return true;
}

int propertyIndex(const PlyElement& e, const std::string& name) {
  for (std::size_t p = 0; p < e.properties.size(); ++p)
    if (e.properties[p].name == name) return int(p);
  return -1;
}

}  // namespace

Result<TriangleMesh> readPlyMesh(const std::string& file) {
  std::ifstream in(file, std::ios::binary);
  if (!in) return Error{fmt::format("{}: cannot open mesh file", file)};
  Result<PlyHeader> header = readHeader(in, file);
  if (!header) return header.error();
  TriangleMesh mesh;
  std::vector<double> scalars, list;
  for (const PlyElement& e : header->elements) {
    const int ix = propertyIndex(e, "x"), iy = propertyIndex(e, "y"), iz = propertyIndex(e, "z");
    if (e.name == "vertex" && (ix < 0 || iy < 0 || iz < 0))
      return Error{fmt::format("{}: PLY vertex element lacks x, y or z", file)};
    for (std::size_t r = 0; r < e.count; ++r) {
      list.clear();
      if (!readRecord(in, header->binary, e, scalars, list))
        return Error{fmt::format("{}: malformed or truncated PLY data in element '{}' record {}", file, e.name, r)};
      if (e.name == "vertex") mesh.vertices.push_back(Vec3{{scalars[ix], scalars[iy], scalars[iz]}});
      if (e.name != "face") continue;
      if (list.size() < 3) return Error{fmt::format("{}: PLY face {} has fewer than 3 vertices", file, r)};
      for (double v : list)
        if (!(v >= 0.0 && v < 4e9)) return Error{fmt::format("{}: PLY face {} has a negative vertex index", file, r)};
      for (std::size_t k = 1; k + 1 < list.size(); ++k)
        mesh.triangles.push_back({std::uint32_t(list[0]), std::uint32_t(list[k]), std::uint32_t(list[k + 1])});
    }
  }
  return mesh;
}

}  // namespace molten
