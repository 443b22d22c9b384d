#include "scene/collider_keys.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <span>

#include <fmt/format.h>

#include "scene/heightmap.h"
#include "scene/mesh_loader.h"

namespace molten {
namespace {

using C = ColliderDesc;
using Keys = std::vector<FieldSpec<C>>;
constexpr const char* kShapeNames[] = {"plane", "box", "sphere", "capsule", "mesh", "heightfield"};

Vec3 toVec3(const Vec3d& a) { return Vec3{{a[0], a[1], a[2]}}; }

template <class S>
std::span<const FieldSpec<S>> all(const std::vector<FieldSpec<S>>& table) { return table; }

/// Box "size": full edge lengths, stored as half extents.
void readBoxSize(const ObjectReader& r, const char* key, C& c, int dim) {
  const Vec3d size = r.vector(key, dim);
  for (int k = 0; k < dim; ++k) {
    if (!(size[k] > 0.0)) r.fail(key, "every entry must be > 0");
    c.halfExtents[k] = 0.5 * size[k];
  }
}

/// "keys": [{"time": s, "translate": [m], "rotate": [deg]}, ...]; rotate is one angle about z in
/// 2D, Euler angles about x, y, z in 3D.
void readMotionKeys(const ObjectReader& r, const char* key, C& c, int dim) {
  for (const double v : c.velocity)
    if (v != 0.0) r.fail(key, "give either velocity (constant motion) or keys, not both");
  for (const ObjectReader& k : r.objects(key)) {
    ColliderKey frame;
    frame.time = k.number("time", kNonNegative);
    if (!c.keys.empty() && !(frame.time > c.keys.back().time)) k.fail("time", "key times must increase");
    frame.translate = toVec3(k.vector("translate", dim, Vec3d{}));
    const Vec3d rot = k.vector("rotate", dim == 2 ? 1 : 3, Vec3d{});
    frame.rotateDegrees = dim == 2 ? Vec3{{0.0, 0.0, rot[0]}} : toVec3(rot);
    k.finish();
    c.keys.push_back(frame);
  }
  if (c.keys.empty()) r.fail(key, "needs at least one key");
}

/// Mesh in scene coordinates: x_scene = scale x_file + offset.
void placeMesh(TriangleMesh& mesh, double scale, const Vec3d& offset) {
  for (Vec3& v : mesh.vertices) v = v * scale + toVec3(offset);
}

void readMeshCollider(const ObjectReader& r, C& c) {
  MeshColliderFile m;
  readFields(r, m, all(meshColliderKeys()));
  const std::string file = sceneRelativePath(r.file(), m.file);
  Result<TriangleMesh> mesh = loadMesh(file);
  if (!mesh) r.fail("file", mesh.error().message);
  placeMesh(*mesh, m.scale, m.offset);
  Vec3 lo = mesh->vertices[0], hi = lo;
  for (const Vec3& v : mesh->vertices)
    for (int k = 0; k < 3; ++k) { lo[k] = std::min(lo[k], v[k]); hi[k] = std::max(hi[k], v[k]); }
  const double extent = std::max({hi[0] - lo[0], hi[1] - lo[1], hi[2] - lo[2]});
  const double voxel = r.has("voxel_size") ? m.voxelSize : extent / 48.0;
  const double padding = r.has("padding") ? m.padding : 3.0 * voxel;
  if (!(voxel > 0.0)) r.fail("file", fmt::format("{}: degenerate mesh: all vertices coincide", file));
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
  c.inside = m.inside;
}

void readHeightfieldCollider(const ObjectReader& r, C& c) {
  HeightfieldFile h;
  readFields(r, h, all(heightfieldKeys()));
  const std::string file = sceneRelativePath(r.file(), h.file);
  HeightmapOptions o;
  o.cellSize = h.cellSize;
  o.verticalScale = h.verticalScale;
  if (r.has("origin")) {
    o.x0 = h.origin[0];
    o.y0 = h.origin[1];
    o.z0 = h.origin[2];
  }
  Result<HeightGrid> grid = loadHeightmap(file, o);
  if (!grid) r.fail("file", grid.error().message);
  c.shape = ColliderShape::Heightfield;
  c.terrain = std::make_shared<HeightGrid>(std::move(grid.value()));
  const HeightGrid& g = *c.terrain;
  c.pivot = {g.x0() + 0.5 * g.cell() * (g.nx() - 1), g.y0() + 0.5 * g.cell() * (g.ny() - 1), g.minHeight()};
}

Vec3d defaultPivot(const C& c) {
  if (c.shape == ColliderShape::Capsule)
    return {0.5 * (c.point[0] + c.pointB[0]), 0.5 * (c.point[1] + c.pointB[1]), 0.5 * (c.point[2] + c.pointB[2])};
  if (c.shape == ColliderShape::Mesh || c.shape == ColliderShape::Heightfield) return c.pivot;
  return c.point;
}

}  // namespace

const std::vector<FieldSpec<ColliderDesc>>& colliderKeys() {
  static const Keys table = {
      {"type",
       ChoiceField<C>{{std::begin(kShapeNames), std::end(kShapeNames)},
                      [](C& c, int v) { c.shape = ColliderShape(v); },
                      [](const C& c) { return int(c.shape); }},
       "", kAny, "the shape; mesh and heightfield are sampled from a file (3D only)", nullptr, kRequired},
      {"name", &C::name, "", kAny, "a label (a vent's surface names it)", "\"collider<index>\""},
      {"friction", &C::friction, "1", kUnit, "tangential motion removed at contact: 0 slip, 1 no-slip"},
      {"stickiness", &C::stickiness, "1/s^2", kNonNegative, "k_stick: pull towards the surface (Clavet Sec. 6)"},
      {"stick_distance", &C::stickDistance, "m", kNonNegative, "d_stick: reach of the pull (> 0 with stickiness)"},
      {"velocity", &C::velocity, "m/s", kAny, "constant velocity (or keys)"},
      {"temperature", &C::temperature, "K", kPositive, "held at this temperature: a heat sink (needs \"thermal\")"},
  };
  return table;
}

std::vector<FieldSpec<ColliderDesc>> colliderShapeKeys(ColliderShape shape) {
  const FieldSpec<C> inside{"inside", &C::inside, "", kAny, "keep particles inside instead of outside"};
  switch (shape) {
    case ColliderShape::Plane:
      return {
          {"point", &C::point, "m", kAny, "a point on the plane", nullptr, kRequired},
          {"normal", &C::normal, "1", kAny, "side the particles stay on (normalised)", nullptr, kRequired},
      };
    case ColliderShape::Box:
      return {
          {"center", &C::point, "m", kAny, "centre", nullptr, kRequired},
          {"size", StructuredField<C>{"vector, every entry > 0", readBoxSize}, "m", kPositive, "edge lengths",
           nullptr, kRequired},
          inside,
      };
    case ColliderShape::Sphere:
      return {
          {"center", &C::point, "m", kAny, "centre", nullptr, kRequired},
          {"radius", &C::radius, "m", kPositive, "radius", nullptr, kRequired},
          inside,
      };
    case ColliderShape::Capsule:
      return {
          {"a", &C::point, "m", kAny, "first end of the axis", nullptr, kRequired},
          {"b", &C::pointB, "m", kAny, "second end of the axis", nullptr, kRequired},
          {"radius", &C::radius, "m", kPositive, "radius", nullptr, kRequired},
      };
    case ColliderShape::Mesh:
    case ColliderShape::Heightfield:
      break;  // meshColliderKeys(), heightfieldKeys()
  }
  return {};
}

const std::vector<FieldSpec<MeshColliderFile>>& meshColliderKeys() {
  using M = MeshColliderFile;
  static const std::vector<FieldSpec<M>> table = {
      {"file", &M::file, "", kAny, "closed triangle mesh: .obj or .ply, relative to the scene file", nullptr,
       kRequired},
      {"scale", &M::scale, "1", kPositive, "x_scene = scale x_file + offset"},
      {"offset", &M::offset, "m", kAny, "translation after scaling"},
      {"voxel_size", &M::voxelSize, "m", kPositive, "signed distance grid spacing", "mesh extent / 48"},
      {"padding", &M::padding, "m", kNonNegative, "grid margin around the mesh", "3 x voxel_size"},
      {"inside", &M::inside, "", kAny, "keep particles inside instead of outside"},
  };
  return table;
}

const std::vector<FieldSpec<HeightfieldFile>>& heightfieldKeys() {
  using H = HeightfieldFile;
  static const std::vector<FieldSpec<H>> table = {
      {"file", &H::file, "", kAny, "height map: ESRI ASCII grid (.asc) or 16-bit PNG, relative to the scene file",
       nullptr, kRequired},
      {"cell_size", &H::cellSize, "m", kPositive, "node spacing (required for PNG)", "the .asc cellsize"},
      {"vertical_scale", &H::verticalScale, "m", kPositive,
       ".asc: metres per stored unit; PNG: metres for the full 16-bit range", "1 (.asc)"},
      {"origin", &H::origin, "m", kAny, "position of node (0, 0) and height offset",
       "the .asc corner, PNG [0, 0, 0]"},
  };
  return table;
}

const std::vector<FieldSpec<ColliderDesc>>& colliderMotionKeys() {
  static const Keys table = {
      {"pivot", &C::pivot, "m", kAny, "rotation centre of the keys", "the shape's centre"},
      {"keys", StructuredField<C>{"list of {time, translate, rotate}", readMotionKeys}, "s, m, degrees", kAny,
       "keyframed pose, linear in between (rotate: one angle in 2D, x y z Euler angles in 3D)"},
  };
  return table;
}

ColliderDesc parseCollider(const ObjectReader& r, int dim, std::size_t index, bool thermal) {
  ColliderDesc c;
  c.name = fmt::format("collider{}", index);
  readFields(r, c, all(colliderKeys()), dim);
  if (c.stickiness > 0.0 && c.stickDistance <= 0.0) r.fail("stick_distance", "must be > 0 when stickiness is set");
  if (c.temperature && !thermal) r.fail("temperature", "needs a \"thermal\" section in the scene");
  if (c.shape == ColliderShape::Mesh || c.shape == ColliderShape::Heightfield) {
    const std::string type = kShapeNames[int(c.shape)];
    if (dim != 3) r.fail("type", fmt::format("\"{}\" colliders need a 3D scene", type));
    if (r.string("file").empty()) r.fail("file", "must not be empty");
    if (c.shape == ColliderShape::Mesh) readMeshCollider(r, c);
    else readHeightfieldCollider(r, c);
  } else {
    readFields(r, c, std::span<const FieldSpec<C>>(colliderShapeKeys(c.shape)), dim);
    if (c.shape == ColliderShape::Plane) normaliseVector(r, "normal", c.normal, dim);
  }
  c.pivot = defaultPivot(c);
  readFields(r, c, all(colliderMotionKeys()), dim);
  r.finish();
  return c;
}

std::string sceneRelativePath(const std::string& sceneFile, const std::string& path) {
  const std::filesystem::path p(path);
  if (p.is_absolute()) return path;
  return (std::filesystem::path(sceneFile).parent_path() / p).lexically_normal().string();
}

std::string colliderKeyReference() {
  std::string out = "## colliders (every type)\n\n" + describeFields(all(colliderKeys()));
  for (const ColliderShape shape : {ColliderShape::Plane, ColliderShape::Box, ColliderShape::Sphere, ColliderShape::Capsule})
    out += fmt::format("\n### colliders (type \"{}\")\n\n", kShapeNames[int(shape)]) +
           describeFields(std::span<const FieldSpec<C>>(colliderShapeKeys(shape)));
  out += "\n### colliders (type \"mesh\", 3D)\n\n" + describeFields(all(meshColliderKeys()));
  out += "\n### colliders (type \"heightfield\", 3D)\n\n" + describeFields(all(heightfieldKeys()));
  out += "\n### colliders: motion (every type)\n\n" + describeFields(all(colliderMotionKeys()));
  return out;
}

}  // namespace molten
