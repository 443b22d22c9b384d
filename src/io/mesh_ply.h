#pragma once
// Surface meshes as binary little-endian PLY: a "vertex" element (x y z, then one float property
// per sampled particle attribute: vx vy vz age temperature ...) and a "face" element of triangles
// ("property list uchar uint vertex_indices"), wound counter-clockwise seen from outside.
// Blender, Houdini and ParaView read it; see docs/meshing.md. And the reading of PLY triangle meshes
// (ascii 1.0 and binary_little_endian 1.0) for mesh colliders.
#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "core/result.h"
#include "core/sdf_grid.h"
#include "io/ply.h"

namespace molten {

struct SurfaceTriangles {
  std::vector<std::array<float, 3>> vertices;            ///< m
  std::vector<std::array<std::uint32_t, 3>> triangles;  ///< counter-clockwise seen from outside
};

struct SurfaceMesh {
  SurfaceTriangles geometry;
  std::vector<PlyColumn> vertexAttributes;  ///< one float value per vertex each
  std::vector<std::string> comments;        ///< header comments ("frame 3", "time 0.125", ...)
};

std::string encodeMeshPly(const SurfaceMesh& mesh);
Status writeMeshPly(const std::string& path, const SurfaceMesh& mesh);

/// Volume enclosed by a closed, consistently wound mesh (divergence theorem: the sum over
/// triangles of det(a, b, c) / 6); positive when the triangles face outwards.
double enclosedVolume(const SurfaceTriangles& mesh);

/// Counts of undirected edges used by a number of faces other than two, and of directed edges
/// used twice (inconsistent winding). Both are zero for a closed, oriented 2-manifold.
struct EdgeCheck {
  std::size_t edges = 0, nonManifold = 0, misoriented = 0;
};
EdgeCheck checkEdges(const SurfaceTriangles& mesh);

/// Reads the "vertex" (x, y, z) and "face" (vertex_indices or vertex_index list) elements; other
/// elements and properties are skipped. Polygons are fanned into triangles. Not validated.
Result<TriangleMesh> readPlyMesh(const std::string& file);

}  // namespace molten
