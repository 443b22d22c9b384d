// Particle surfaces over OpenVDB: spheres -> level set -> smoothing -> mesh. One of the two
// translation units that include OpenVDB (see vdb.h).
#include <algorithm>
#include <cmath>

#include <fmt/format.h>
#include <openvdb/openvdb.h>
#include <openvdb/io/File.h>
#include <openvdb/tools/LevelSetFilter.h>
#include <openvdb/tools/ParticlesToLevelSet.h>
#include <openvdb/tools/VolumeToMesh.h>

#include "io/atomic_file.h"
#include "vdb/vdb_plugin.h"

namespace molten {
namespace {

/// The particle list ParticlesToLevelSet asks for; one radius for all, so positions only.
class CentreList {
 public:
  using PosType = openvdb::Vec3R;
  explicit CentreList(std::span<const std::array<float, 3>> c) : c_(c) {}
  std::size_t size() const { return c_.size(); }
  void getPos(std::size_t n, openvdb::Vec3R& xyz) const { xyz = openvdb::Vec3R(c_[n][0], c_[n][1], c_[n][2]); }

 private:
  std::span<const std::array<float, 3>> c_;
};

openvdb::FloatGrid::Ptr particleLevelSet(std::span<const std::array<float, 3>> centres, const LevelSetParams& p) {
  // A 3-voxel band: every sphere costs (radius + band)^3 voxels to rasterise, and the filter's
  // tracker keeps the band as the surface moves, so a wider one buys nothing but time.
  openvdb::FloatGrid::Ptr grid = openvdb::createLevelSet<openvdb::FloatGrid>(p.voxel, 3.0f);
  openvdb::tools::ParticlesToLevelSet<openvdb::FloatGrid> raster(*grid);
  raster.rasterizeSpheres(CentreList(centres), p.radius);
  raster.finalize(true);
  openvdb::tools::LevelSetFilter<openvdb::FloatGrid> filter(*grid);
  for (int i = 0; i < p.smoothing; ++i) filter.gaussian(1);
  if (p.erosion > 0.0) filter.offset(float(p.erosion));  // positive offset moves the surface inwards
  grid->setName("surface");
  return grid;
}

Status writeLevelSet(const openvdb::FloatGrid::Ptr& grid, const std::string& path) {
  const std::string tmp = temporaryPath(path);
  try {
    openvdb::io::File file(tmp);
    file.write(openvdb::GridPtrVec{grid});
    file.close();
  } catch (const std::exception& e) {
    return Error{fmt::format("{}: cannot write level set ({})", path, e.what())};
  }
  return commitTemporary(tmp, path);
}

}  // namespace

namespace vdb_plugin {

Result<SurfaceTriangles> meshParticleSurface(std::span<const std::array<float, 3>> centres, const LevelSetParams& p,
                                         const std::string& levelSetPath) {
  if (!(p.voxel > 0.0) || !(p.radius >= 1.5 * p.voxel))
    return Error{fmt::format("the particle radius ({} m) must be at least 1.5 voxels ({} m each)", p.radius, p.voxel)};
  openvdb::initialize();
  SurfaceTriangles mesh;
  if (centres.empty()) return mesh;
  std::vector<openvdb::Vec3s> points;
  std::vector<openvdb::Vec3I> triangles;
  std::vector<openvdb::Vec4I> quads;
  // OpenVDB reports what it cannot do by exceptions (a transform's scale, memory); none leaves
  // the plug-in.
  try {
    openvdb::FloatGrid::Ptr grid = particleLevelSet(centres, p);
    if (!levelSetPath.empty())
      if (Status s = writeLevelSet(grid, levelSetPath); !s) return s.error();
    openvdb::tools::volumeToMesh(*grid, points, triangles, quads, 0.0, 0.0);
  } catch (const std::exception& e) {
    return Error{fmt::format("OpenVDB could not build the surface (voxel {} m, radius {} m): {}", p.voxel, p.radius,
                             e.what())};
  }
  mesh.vertices.resize(points.size());
  std::transform(points.begin(), points.end(), mesh.vertices.begin(),
                 [](const openvdb::Vec3s& v) { return std::array<float, 3>{v[0], v[1], v[2]}; });
  // OpenVDB winds faces clockwise seen from outside (Houdini's convention); PLY readers expect
  // counter-clockwise, so every face is reversed.
  mesh.triangles.reserve(triangles.size() + 2 * quads.size());
  for (const auto& t : triangles) mesh.triangles.push_back({t[2], t[1], t[0]});
  for (const auto& q : quads) {
    mesh.triangles.push_back({q[2], q[1], q[0]});
    mesh.triangles.push_back({q[3], q[2], q[0]});
  }
  return mesh;
}

}  // namespace vdb_plugin
}  // namespace molten
