#include "scene/mesh_loader.h"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

#include <fmt/format.h>

#include "io/mesh_ply.h"

namespace molten {
namespace {

std::string lowerExtension(const std::string& file) {
  std::string ext = std::filesystem::path(file).extension().string();
  for (char& ch : ext) ch = char(std::tolower(static_cast<unsigned char>(ch)));
  return ext;
}

/// One OBJ face corner "i", "i/t", "i//n" or "i/t/n"; negative i counts back from the last vertex.
bool objIndex(const std::string& token, std::size_t vertexCount, std::uint32_t& out) {
  const std::string head = token.substr(0, token.find('/'));
  char* end = nullptr;
  const long i = std::strtol(head.c_str(), &end, 10);
  if (head.empty() || *end != '\0' || i == 0) return false;
  const long resolved = i > 0 ? i - 1 : long(vertexCount) + i;
  if (resolved < 0) return false;
  out = std::uint32_t(resolved);
  return true;
}

Status objFace(std::istringstream& in, TriangleMesh& mesh, const std::string& where) {
  std::vector<std::uint32_t> corners;
  std::string token;
  while (in >> token) {
    std::uint32_t i = 0;
    if (!objIndex(token, mesh.vertices.size(), i))
      return Error{fmt::format("{}: bad face index '{}'", where, token)};
    corners.push_back(i);
  }
  if (corners.size() < 3) return Error{fmt::format("{}: a face needs at least 3 vertices", where)};
  for (std::size_t k = 1; k + 1 < corners.size(); ++k)
    mesh.triangles.push_back({corners[0], corners[k], corners[k + 1]});
  return okStatus();
}

}  // namespace

Result<TriangleMesh> loadObj(const std::string& file) {
  std::ifstream in(file);
  if (!in) return Error{fmt::format("{}: cannot open mesh file", file)};
  TriangleMesh mesh;
  std::string line;
  for (int number = 1; std::getline(in, line); ++number) {
    std::istringstream fields(line);
    std::string tag;
    if (!(fields >> tag) || tag[0] == '#') continue;
    const std::string where = fmt::format("{}:{}", file, number);
    if (tag == "v") {
      Vec3 v;
      if (!(fields >> v[0] >> v[1] >> v[2])) return Error{fmt::format("{}: a vertex needs x y z numbers", where)};
      mesh.vertices.push_back(v);
    } else if (tag == "f") {
      if (Status s = objFace(fields, mesh, where); !s) return s.error();
    }
    // Other records (vn, vt, o, g, s, usemtl, mtllib, l) do not change the solid.
  }
  if (Status s = validateMesh(mesh, file); !s) return s.error();
  return mesh;
}

Result<TriangleMesh> loadPly(const std::string& file) {
  Result<TriangleMesh> mesh = readPlyMesh(file);
  if (!mesh) return mesh;
  if (Status s = validateMesh(*mesh, file); !s) return s.error();
  return mesh;
}

Result<TriangleMesh> loadMesh(const std::string& file) {
  std::error_code ec;  // a name the file system refuses (too long, say) is an error here, not a throw
  if (!std::filesystem::exists(file, ec))
    return Error{fmt::format("{}: mesh file not found{}", file, ec ? " (" + ec.message() + ")" : "")};
  const std::string ext = lowerExtension(file);
  if (ext == ".obj") return loadObj(file);
  if (ext == ".ply") return loadPly(file);
  return Error{fmt::format("{}: unknown mesh format '{}' (use .obj or .ply)", file, ext)};
}

namespace {

/// The inside of a solid is its winding number (sdf_grid.h), which only a closed surface defines:
/// every edge, with vertices welded by position, must be shared by at least two faces.
Status checkClosed(const std::vector<Vec3>& vertices, const std::vector<std::array<std::uint32_t, 3>>& triangles,
                   const std::string& file) {
  std::map<std::array<double, 3>, std::uint32_t> weld;
  std::vector<std::uint32_t> canonical(vertices.size());
  for (std::size_t i = 0; i < vertices.size(); ++i) {
    const Vec3& v = vertices[i];
    canonical[i] = weld.try_emplace({v[0], v[1], v[2]}, std::uint32_t(i)).first->second;
  }
  std::map<std::pair<std::uint32_t, std::uint32_t>, int> edges;
  for (const auto& t : triangles)
    for (int k = 0; k < 3; ++k) {
      const std::uint32_t a = canonical[t[k]], b = canonical[t[(k + 1) % 3]];
      if (a != b) ++edges[{std::min(a, b), std::max(a, b)}];
    }
  std::size_t open = 0;
  std::pair<std::uint32_t, std::uint32_t> first{};
  for (const auto& [edge, faces] : edges)
    if (faces < 2 && open++ == 0) first = edge;
  if (open == 0) return okStatus();
  return Error{fmt::format("{}: open mesh: {} edges belong to one face only (the first between vertices {} and {}); a "
                           "mesh collider must be a closed surface (use a heightfield for terrain)",
                           file, open, first.first + 1, first.second + 1)};
}

}  // namespace

Status validateMesh(TriangleMesh& mesh, const std::string& file) {
  if (mesh.triangles.empty()) return Error{fmt::format("{}: degenerate mesh: no faces", file)};
  for (const Vec3& v : mesh.vertices)
    if (!isFinite(v)) return Error{fmt::format("{}: degenerate mesh: non-finite vertex coordinate", file)};
  for (const auto& t : mesh.triangles)
    for (std::uint32_t i : t)
      if (i >= mesh.vertices.size())
        return Error{fmt::format("{}: face index {} out of range ({} vertices)", file, i + 1, mesh.vertices.size())};
  const std::vector<std::array<std::uint32_t, 3>> all = mesh.triangles;
  std::vector<std::array<std::uint32_t, 3>> kept;
  for (const auto& t : mesh.triangles) {
    const Vec3 n = cross(mesh.vertices[t[1]] - mesh.vertices[t[0]], mesh.vertices[t[2]] - mesh.vertices[t[0]]);
    if (squaredNorm(n) > 0.0) kept.push_back(t);
  }
  if (kept.empty()) return Error{fmt::format("{}: degenerate mesh: every face has zero area", file)};
  mesh.triangles = std::move(kept);
  Vec3 lo = mesh.vertices[mesh.triangles[0][0]], hi = lo;
  for (const auto& t : mesh.triangles)
    for (std::uint32_t i : t)
      for (int k = 0; k < 3; ++k) {
        lo[k] = std::min(lo[k], mesh.vertices[i][k]);
        hi[k] = std::max(hi[k], mesh.vertices[i][k]);
      }
  for (int k = 0; k < 3; ++k)
    if (!(hi[k] > lo[k]))
      return Error{fmt::format("{}: degenerate mesh: flat (no thickness along {}), not a solid", file, "xyz"[k])};
  return checkClosed(mesh.vertices, all, file);
}

}  // namespace molten
