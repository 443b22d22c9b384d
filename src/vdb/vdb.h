#pragma once
// The narrow door to OpenVDB: only src/vdb/vdb_mesh.cpp and src/vdb/vdb_points.cpp include it
// (each costs ~1 GB and up to a minute and a half to compile), and they build the plug-in
// libmolten_vdb.so, which these functions open on first use (vdb_loader.cpp, vdb_plugin.h).
// Particle level sets and their meshes, and VDB point caches. Where the plug-in cannot be loaded,
// or in a build with MOLTEN_WITH_OPENVDB=OFF (src/vdb/vdb_disabled.cpp), every function returns
// an Error that says why.
#include <array>
#include <span>
#include <string>
#include <string_view>

#include "core/result.h"
#include "io/mesh_ply.h"
#include "io/ply.h"

namespace molten {

/// True when this build has OpenVDB (CMake option MOLTEN_WITH_OPENVDB) and its plug-in loads.
bool vdbAvailable();
/// "FEATURE needs OpenVDB, but this molten was built with -DMOLTEN_WITH_OPENVDB=OFF ..." or, where
/// the plug-in does not load, which paths were tried and why.
std::string vdbUnavailableMessage(std::string_view feature);

/// Particles -> narrow-band level set, as resolved by the caller (see pipeline/mesh_cache.h).
struct LevelSetParams {
  double radius = 0.1;   ///< m, radius of the sphere rasterised around each particle (>= 1.5 voxels)
  double voxel = 0.05;   ///< m, voxel edge
  double erosion = 0.0;  ///< m, inward offset after smoothing (undoes the spheres' overhang)
  int smoothing = 1;     ///< passes of the level-set Gaussian filter
};

/// Rasterises spheres around the centres (OpenVDB ParticlesToLevelSet), smooths and erodes the
/// level set (LevelSetFilter) and extracts its zero crossing (volumeToMesh), quads split into
/// triangles. If levelSetPath is not empty the level set is also written there as a .vdb
/// (grid "surface", class level set), atomically.
Result<SurfaceTriangles> meshParticleSurface(std::span<const std::array<float, 3>> centres,
                                         const LevelSetParams& params, const std::string& levelSetPath);

/// A frame as a VDB point cache: one PointDataGrid "points" with P, v (vec3s), id (int32) and
/// every other float column (age, temperature, ...) as a float attribute. Written atomically.
Status writeVdbPoints(const std::string& path, const ParticleFrame& frame);
/// Reads a file written by writeVdbPoints (or any VDB with one PointDataGrid holding float,
/// int32 and vec3s attributes) back into columns x y z [vx vy vz] ..., ordered by id if present.
Result<ParticleFrame> readVdbPoints(const std::string& path);

}  // namespace molten
