#include "io/mesh_ply.h"

#include <algorithm>
#include <cstring>

#include <fmt/format.h>

#include "io/atomic_file.h"

namespace molten {

std::string encodeMeshPly(const SurfaceMesh& mesh) {
  const SurfaceTriangles& g = mesh.geometry;
  std::string out = "ply\nformat binary_little_endian 1.0\ncomment molten surface mesh\n";
  for (const std::string& c : mesh.comments) out += "comment " + c + "\n";
  out += fmt::format("element vertex {}\nproperty float x\nproperty float y\nproperty float z\n", g.vertices.size());
  for (const PlyColumn& c : mesh.vertexAttributes) out += fmt::format("property float {}\n", c.name);
  out += fmt::format("element face {}\nproperty list uchar uint vertex_indices\nend_header\n", g.triangles.size());
  const std::size_t header = out.size(), stride = 4 * (3 + mesh.vertexAttributes.size());
  out.resize(header + g.vertices.size() * stride + g.triangles.size() * 13);
  char* p = out.data() + header;
  // x86-64 and aarch64 are little-endian, as the format line says.
  for (std::size_t i = 0; i < g.vertices.size(); ++i) {
    std::memcpy(p, g.vertices[i].data(), 12);
    p += 12;
    for (const PlyColumn& c : mesh.vertexAttributes) {
      std::memcpy(p, &c.values[i], 4);
      p += 4;
    }
  }
  for (const auto& t : g.triangles) {
    *p++ = char(3);
    std::memcpy(p, t.data(), 12);
    p += 12;
  }
  return out;
}

Status writeMeshPly(const std::string& path, const SurfaceMesh& mesh) {
  for (const PlyColumn& c : mesh.vertexAttributes)
    if (c.values.size() != mesh.geometry.vertices.size())
      return Error{fmt::format("{}: attribute {} has {} values for {} vertices", path, c.name, c.values.size(),
                               mesh.geometry.vertices.size())};
  return writeFileAtomic(path, encodeMeshPly(mesh));
}

double enclosedVolume(const SurfaceTriangles& mesh) {
  double sum = 0.0;  // sum of signed tetrahedra (origin, a, b, c)
  for (const auto& t : mesh.triangles) {
    const auto& a = mesh.vertices[t[0]];
    const auto& b = mesh.vertices[t[1]];
    const auto& c = mesh.vertices[t[2]];
    sum += double(a[0]) * (double(b[1]) * c[2] - double(b[2]) * c[1]) -
           double(a[1]) * (double(b[0]) * c[2] - double(b[2]) * c[0]) +
           double(a[2]) * (double(b[0]) * c[1] - double(b[1]) * c[0]);
  }
  return sum / 6.0;
}

EdgeCheck checkEdges(const SurfaceTriangles& mesh) {
  std::vector<std::uint64_t> directed;
  directed.reserve(mesh.triangles.size() * 3);
  for (const auto& t : mesh.triangles)
    for (int k = 0; k < 3; ++k) directed.push_back((std::uint64_t(t[k]) << 32) | t[(k + 1) % 3]);
  std::sort(directed.begin(), directed.end());
  EdgeCheck check;
  for (std::size_t i = 1; i < directed.size(); ++i) check.misoriented += directed[i] == directed[i - 1];
  std::vector<std::uint64_t> undirected(directed.size());
  std::transform(directed.begin(), directed.end(), undirected.begin(), [](std::uint64_t e) {
    const std::uint64_t a = e >> 32, b = e & 0xffffffffu;
    return a < b ? (a << 32) | b : (b << 32) | a;
  });
  std::sort(undirected.begin(), undirected.end());
  for (std::size_t i = 0; i < undirected.size();) {
    std::size_t j = i;
    while (j < undirected.size() && undirected[j] == undirected[i]) ++j;
    ++check.edges;
    check.nonManifold += (j - i) != 2;
    i = j;
  }
  return check;
}

}  // namespace molten
