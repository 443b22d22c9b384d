#pragma once
// The VDB plug-in's side of vdb.h: libmolten_vdb.so holds the two OpenVDB translation units and
// is loaded on first use (vdb_loader.cpp), so a process that never meshes or writes VDB does not
// map OpenVDB, whose relocations alone leave much of it resident (docs/meshing.md).
#include <array>
#include <span>
#include <string>

#include "core/result.h"
#include "io/mesh_ply.h"
#include "io/ply.h"
#include "vdb/vdb.h"

namespace molten {

/// What the plug-in exports, by one C symbol (kVdbPluginEntry). The plug-in is built with the
/// same compiler and libraries as its host, so C++ types cross the boundary as they are.
struct VdbPluginApi {
  int version;
  Result<SurfaceTriangles> (*meshParticleSurface)(std::span<const std::array<float, 3>>, const LevelSetParams&,
                                                  const std::string&);
  Status (*writeVdbPoints)(const std::string&, const ParticleFrame&);
  Result<ParticleFrame> (*readVdbPoints)(const std::string&);
};
/// Raised whenever VdbPluginApi changes; the loader refuses a plug-in of another version.
inline constexpr int kVdbPluginVersion = 1;
inline constexpr const char* kVdbPluginEntry = "molten_vdb_plugin_api";

/// The implementations (vdb_mesh.cpp, vdb_points.cpp), as vdb.h documents them.
namespace vdb_plugin {
Result<SurfaceTriangles> meshParticleSurface(std::span<const std::array<float, 3>> centres,
                                             const LevelSetParams& params, const std::string& levelSetPath);
Status writeVdbPoints(const std::string& path, const ParticleFrame& frame);
Result<ParticleFrame> readVdbPoints(const std::string& path);
}  // namespace vdb_plugin

}  // namespace molten
