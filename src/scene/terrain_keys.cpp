#include "scene/terrain_keys.h"

#include <filesystem>

#include <fmt/format.h>

#include "scene/heightmap.h"
#include "scene/mesh_loader.h"

namespace molten {
namespace {

Vec3 toVec3(const Vec3d& a) { return Vec3{{a[0], a[1], a[2]}}; }

/// Mesh in scene coordinates: x_scene = scale x_file + offset.
void placeMesh(TriangleMesh& mesh, double scale, const Vec3d& offset) {
  for (Vec3& v : mesh.vertices) v = v * scale + toVec3(offset);
}

void readMeshCollider(const ObjectReader& r, ColliderDesc& c) {
  const std::string file = sceneRelativePath(r.file(), r.string("file"));
  Result<TriangleMesh> mesh = loadMesh(file);
  if (!mesh) r.fail("file", mesh.error().message);
  placeMesh(*mesh, r.number("scale", 1.0, kPositive), r.vector("offset", 3, Vec3d{}));
  Vec3 lo = mesh->vertices[0], hi = lo;
  for (const Vec3& v : mesh->vertices)
    for (int k = 0; k < 3; ++k) { lo[k] = std::min(lo[k], v[k]); hi[k] = std::max(hi[k], v[k]); }
  const double extent = std::max({hi[0] - lo[0], hi[1] - lo[1], hi[2] - lo[2]});
  const double voxel = r.number("voxel_size", extent / 48.0, kPositive);
  const double padding = r.number("padding", 3.0 * voxel, kNonNegative);
  const auto n = SdfGrid::nodeCount(*mesh, voxel, padding);
  if (double(n[0]) * double(n[1]) * double(n[2]) > double(kMaxSdfNodes))
    r.fail("voxel_size", fmt::format("gives a {}x{}x{} distance grid (limit {} nodes): use a larger voxel",
                                     n[0], n[1], n[2], kMaxSdfNodes));
  auto grid = std::make_shared<SdfGrid>(SdfGrid::fromMesh(*mesh, voxel, padding));
  const auto size = grid->size();
  bool any = false;
  for (int k = 0; k < size[2] && !any; ++k)
    for (int j = 0; j < size[1] && !any; ++j)
      for (int i = 0; i < size[0] && !any; ++i) any = grid->node(i, j, k) < 0.0;
  if (!any) r.fail("file", fmt::format("{}: degenerate mesh: encloses no grid node (open, or thinner than voxel_size {})", file, voxel));
  c.shape = ColliderShape::Mesh;
  c.mesh = grid;
  c.pivot = {0.5 * (lo[0] + hi[0]), 0.5 * (lo[1] + hi[1]), 0.5 * (lo[2] + hi[2])};
  c.inside = r.boolean("inside", false);
}

void readHeightfieldCollider(const ObjectReader& r, ColliderDesc& c) {
  const std::string file = sceneRelativePath(r.file(), r.string("file"));
  HeightmapOptions o;
  if (r.has("cell_size")) o.cellSize = r.number("cell_size", kPositive);
  if (r.has("vertical_scale")) o.verticalScale = r.number("vertical_scale", kPositive);
  if (r.has("origin")) {
    const Vec3d origin = r.vector("origin", 3);
    o.x0 = origin[0];
    o.y0 = origin[1];
    o.z0 = origin[2];
  }
  Result<HeightGrid> grid = loadHeightmap(file, o);
  if (!grid) r.fail("file", grid.error().message);
  c.shape = ColliderShape::Heightfield;
  c.terrain = std::make_shared<HeightGrid>(std::move(grid.value()));
  const HeightGrid& g = *c.terrain;
  c.pivot = {g.x0() + 0.5 * g.cell() * (g.nx() - 1), g.y0() + 0.5 * g.cell() * (g.ny() - 1), g.minHeight()};
}

Vec3d defaultPivot(const ColliderDesc& c) {
  if (c.shape == ColliderShape::Capsule)
    return {0.5 * (c.point[0] + c.pointB[0]), 0.5 * (c.point[1] + c.pointB[1]), 0.5 * (c.point[2] + c.pointB[2])};
  if (c.shape == ColliderShape::Mesh || c.shape == ColliderShape::Heightfield) return c.pivot;
  return c.point;
}

}  // namespace

std::string sceneRelativePath(const std::string& sceneFile, const std::string& path) {
  const std::filesystem::path p(path);
  if (p.is_absolute()) return path;
  return (std::filesystem::path(sceneFile).parent_path() / p).lexically_normal().string();
}

void readSampledCollider(const ObjectReader& r, const std::string& type, int dim, ColliderDesc& c) {
  if (dim != 3) r.fail("type", fmt::format("\"{}\" colliders need a 3D scene", type));
  if (r.string("file").empty()) r.fail("file", "must not be empty");
  if (type == "mesh") readMeshCollider(r, c);
  else readHeightfieldCollider(r, c);
}

void readColliderMotion(const ObjectReader& r, int dim, ColliderDesc& c) {
  c.pivot = r.vector("pivot", dim, defaultPivot(c));
  if (!r.has("keys")) return;
  for (const double v : c.velocity)
    if (v != 0.0) r.fail("keys", "give either velocity (constant motion) or keys, not both");
  for (const ObjectReader& k : r.objects("keys")) {
    ColliderKey key;
    key.time = k.number("time", kNonNegative);
    if (!c.keys.empty() && !(key.time > c.keys.back().time)) k.fail("time", "key times must increase");
    key.translate = toVec3(k.vector("translate", dim, Vec3d{}));
    // 2D: one angle about z; 3D: Euler angles about x, y, z.
    const Vec3d rot = k.vector("rotate", dim == 2 ? 1 : 3, Vec3d{});
    key.rotateDegrees = dim == 2 ? Vec3{{0.0, 0.0, rot[0]}} : toVec3(rot);
    k.finish();
    c.keys.push_back(key);
  }
  if (c.keys.empty()) r.fail("keys", "needs at least one key");
}

}  // namespace molten
