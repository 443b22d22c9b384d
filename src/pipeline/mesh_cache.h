#pragma once
// `molten mesh`: a surface mesh per cached frame (particles -> OpenVDB level set -> triangles,
// with particle attributes sampled on the vertices), written as binary PLY; optionally the level
// set itself as .vdb. See docs/meshing.md.
#include <optional>
#include <string>

#include "core/result.h"
#include "io/mesh_ply.h"
#include "io/ply.h"
#include "pipeline/frame_jobs.h"
#include "vdb/vdb.h"

namespace molten {

/// How a frame's particles become a surface. Lengths in m; 0 means "derive from the spacing".
struct SurfaceSettings {
  double spacing = 0.05;  ///< m, > 0: the particle spacing (the cached scene's particle_spacing)
  double radius = 0.0;    ///< m: sphere radius per particle; 0: 1.5 x spacing
  double voxel = 0.0;     ///< m: voxel edge; 0: 2/3 x spacing (so the default radius is 2.25 voxels)
  int smoothing = 1;      ///< >= 0: Gaussian passes over the level set
};

/// Level-set parameters for the settings: the spheres are eroded by radius - spacing/2 so that the
/// surface lies half a spacing outside the outermost particles, where the material they stand for
/// ends. Errors name the setting (radius below 1.5 voxels, non-positive lengths).
Result<LevelSetParams> resolveSurface(const SurfaceSettings& settings);

/// The surface of one frame (3D positions x y z), with vertex attributes sampled from the
/// particles over a support of 2 x radius; levelSetPath as meshParticleSurface.
Result<SurfaceMesh> meshFrame(const ParticleFrame& particles, const SurfaceSettings& settings,
                              const std::string& levelSetPath = {});

struct MeshOptions {
  std::string cache;                          ///< a cache directory written by `molten run`
  std::optional<std::string> outputDirectory; ///< default: <cache>/mesh
  std::optional<double> radius, voxel;        ///< m, override the SurfaceSettings defaults
  std::optional<std::string> frames;          ///< "A:B", "A:", ":B" or "A" (default: all written)
  bool levelSets = false;                     ///< also write surface_NNNN.vdb
  int threads = 0;                            ///< 0: all hardware threads
  bool force = false;                         ///< redo frames this job already meshed
  FrameJobSink progress;                      ///< after each frame (from one thread at a time)
};

struct MeshSummary {
  std::string directory;
  int firstFrame = 0, lastFrame = 0;
  std::size_t vertices = 0, triangles = 0;  ///< of the last frame meshed now (0 if it was skipped)
  double secondsPerFrame = 0.0;             ///< wall time per frame meshed now
  int meshed = 0, skipped = 0;              ///< frames meshed now, and frames this job had meshed already
};

Result<MeshSummary> meshCache(const MeshOptions& options);

/// Name of frame k's mesh (surface_0003.ply) and level set (surface_0003.vdb).
std::string meshFileName(int frame);
std::string levelSetFileName(int frame);

}  // namespace molten
