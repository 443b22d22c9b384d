#include "pipeline/mesh_cache.h"

#include <filesystem>
#include <system_error>

#include <fmt/format.h>

#include "core/parallel.h"
#include "pipeline/cache_frames.h"
#include "pipeline/render_cache.h"
#include "pipeline/surface_sampling.h"

namespace molten {
namespace fs = std::filesystem;

std::string meshFileName(int frame) { return fmt::format("surface_{:04d}.ply", frame); }
std::string levelSetFileName(int frame) { return fmt::format("surface_{:04d}.vdb", frame); }

namespace {
constexpr double kMaxVoxelsPerSpacing = 16.0;  ///< the default is 1.5
constexpr double kMaxRadiusVoxels = 64.0;      ///< the default is 2.25
}  // namespace

Result<LevelSetParams> resolveSurface(const SurfaceSettings& s) {
  if (!(s.spacing > 0.0)) return Error{fmt::format("particle spacing must be > 0 m, got {}", s.spacing)};
  if (s.radius < 0.0 || s.voxel < 0.0) return Error{"--radius and --voxel must be > 0 m"};
  if (s.smoothing < 0) return Error{"smoothing passes must be >= 0"};
  LevelSetParams p;
  p.radius = s.radius > 0.0 ? s.radius : 1.5 * s.spacing;
  p.voxel = s.voxel > 0.0 ? s.voxel : s.spacing / 1.5;
  p.erosion = std::max(0.0, p.radius - 0.5 * s.spacing);
  p.smoothing = s.smoothing;
  if (p.radius < 1.5 * p.voxel)
    return Error{fmt::format("--radius {} m is under 1.5 voxels of {} m: raise it or lower --voxel", p.radius, p.voxel)};
  // Each sphere rasterises (radius / voxel + band)^3 voxels: past these the surface is no finer,
  // only slower, and far past them the level set's memory is out of reach.
  if (p.voxel < s.spacing / kMaxVoxelsPerSpacing)
    return Error{fmt::format("--voxel {} m is finer than 1/{} of the particle spacing ({} m): a surface needs no finer "
                             "voxels", p.voxel, kMaxVoxelsPerSpacing, s.spacing)};
  if (p.radius > kMaxRadiusVoxels * p.voxel)
    return Error{fmt::format("--radius {} m is over {} voxels of {} m: raise --voxel or lower --radius", p.radius,
                             kMaxRadiusVoxels, p.voxel)};
  return p;
}

Result<SurfaceMesh> meshFrame(const ParticleFrame& particles, const SurfaceSettings& settings,
                              const std::string& levelSetPath) {
  auto params = resolveSurface(settings);
  if (!params) return params.error();
  const std::vector<std::array<float, 3>> centres = framePositions(particles);
  auto geometry = meshParticleSurface(centres, params.value(), levelSetPath);
  if (!geometry) return geometry.error();
  SurfaceMesh mesh;
  mesh.geometry = std::move(geometry.value());
  mesh.vertexAttributes = sampleParticleAttributes(particles, mesh.geometry.vertices, 2.0 * params->radius);
  for (const std::string& c : particles.comments)  // frame and time; not the cache's own banner
    if (c != "molten particle cache") mesh.comments.push_back(c);
  mesh.comments.push_back(fmt::format("radius {}", params->radius));
  mesh.comments.push_back(fmt::format("voxel {}", params->voxel));
  return mesh;
}

namespace {

Result<SurfaceSettings> settingsFor(const CacheManifest& cache, const MeshOptions& options) {
  if (cache.dimension != 3)
    return Error{fmt::format("{}: a {}D cache has no surface to mesh (molten mesh needs a 3D scene)",
                             cache.directory, cache.dimension)};
  SurfaceSettings s;
  s.spacing = cache.particleSpacing;
  if (options.radius) s.radius = *options.radius;
  if (options.voxel) s.voxel = *options.voxel;
  if (auto p = resolveSurface(s); !p) return Error{fmt::format("{}: {}", cache.directory, p.error().message)};
  return s;
}

struct MeshedSize {
  std::size_t vertices = 0, triangles = 0;
};

Status meshOneFrame(const CacheManifest& cache, const SurfaceSettings& s, const MeshOptions& options,
                    const std::string& out, int f, MeshedSize& size) {
  auto frame = readCacheFrame(cacheFramePath(cache, f));
  if (!frame) return frame.error();
  const std::string levelSet = options.levelSets ? (fs::path(out) / levelSetFileName(f)).string() : std::string();
  auto mesh = meshFrame(frame.value(), s, levelSet);
  if (!mesh) return Error{fmt::format("{}: {}", cacheFramePath(cache, f), mesh.error().message)};
  if (Status w = writeMeshPly((fs::path(out) / meshFileName(f)).string(), mesh.value()); !w) return w;
  size = {mesh->geometry.vertices.size(), mesh->geometry.triangles.size()};
  return okStatus();
}

}  // namespace

Result<MeshSummary> meshCache(const MeshOptions& options) {
  auto cache = readCacheManifest(options.cache);
  if (!cache) return cache.error();
  FrameSpan span{1, cache->framesWritten};
  if (options.frames) {
    auto parsed = parseFrameSpan(*options.frames, cache->framesWritten);
    if (!parsed) return parsed.error();
    span = parsed.value();
  }
  auto settings = settingsFor(cache.value(), options);
  if (!settings) return settings.error();
  if (!vdbAvailable()) return Error{vdbUnavailableMessage("molten mesh")};
  MeshSummary summary;
  summary.directory = options.outputDirectory.value_or((fs::path(options.cache) / "mesh").string());
  std::error_code ec;
  fs::create_directories(summary.directory, ec);
  if (ec) return Error{fmt::format("{}: cannot create output directory ({})", summary.directory, ec.message())};
  ThreadLimit limit(options.threads);
  const std::string out = summary.directory;
  std::vector<MeshedSize> sizes(std::size_t(span.last - span.first + 1));
  FrameJob job;
  job.first = span.first;
  job.last = span.last;
  job.stampFile = (fs::path(out) / "mesh_job.json").string();
  job.settings = {{"spacing", settings->spacing}, {"radius", settings->radius}, {"voxel", settings->voxel},
                  {"smoothing", settings->smoothing}, {"level_sets", options.levelSets}};
  job.force = options.force;
  job.input = [&](int f) { return cacheFramePath(cache.value(), f); };
  job.outputs = [&](int f) {
    std::vector<std::string> files{(fs::path(out) / meshFileName(f)).string()};
    if (options.levelSets) files.push_back((fs::path(out) / levelSetFileName(f)).string());
    return files;
  };
  job.make = [&](int f) {
    return meshOneFrame(cache.value(), settings.value(), options, out, f, sizes[std::size_t(f - span.first)]);
  };
  job.progress = options.progress;
  auto done = runFrameJob(job);
  if (!done) return done.error();
  summary.firstFrame = span.first;
  summary.lastFrame = span.last;
  summary.vertices = sizes.back().vertices;
  summary.triangles = sizes.back().triangles;
  summary.meshed = done->made;
  summary.skipped = done->skipped;
  summary.secondsPerFrame = done->made > 0 ? done->wallSeconds / done->made : 0.0;
  return summary;
}

}  // namespace molten
