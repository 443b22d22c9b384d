#include "pipeline/cache_frames.h"

#include <filesystem>

#include <fmt/format.h>

#include "io/strict_json.h"
#include "scene/scene.h"
#include "vdb/vdb.h"

namespace molten {
namespace fs = std::filesystem;

Result<CacheManifest> readCacheManifest(const std::string& directory) {
  CacheManifest info;
  info.directory = directory;
  info.manifest = (fs::path(directory) / "manifest.json").string();
  info.particleSpacing = Scene{}.particleSpacing;
  if (!fs::is_directory(directory)) return Error{fmt::format("{}: no such cache directory", directory)};
  if (!fs::exists(info.manifest)) return Error{fmt::format("{}: not a molten cache (no manifest.json)", directory)};
  try {
    const nlohmann::json m = readJsonFile(info.manifest);
    info.dimension = m.value("dimension", 3);
    info.fps = m.value("fps", 24.0);
    info.framesWritten = m.value("frames_written", 0);
    info.format = m.value("format", std::string("ply"));
    const nlohmann::json scene = m.value("scene", nlohmann::json::object());
    info.particleSpacing = scene.value("particle_spacing", info.particleSpacing);
    if (scene.contains("output") && scene["output"].contains("preview")) info.preview = scene["output"]["preview"];
    const nlohmann::json frames = m.value("frames", nlohmann::json::array());
    for (int k = 1; k <= info.framesWritten; ++k) {
      const std::size_t at = std::size_t(k - 1);
      const bool listed = frames.is_array() && at < frames.size() && frames[at].value("frame", 0) == k;
      info.frameTimes.push_back(listed ? frames[at].value("time", k / info.fps) : k / info.fps);
    }
  } catch (const std::exception& e) {
    return Error{fmt::format("{}: not a molten cache ({})", directory, e.what())};
  }
  if (info.format != "ply" && info.format != "vdb")
    return Error{fmt::format("{}: unknown cache format \"{}\" (expected ply or vdb)", info.manifest, info.format)};
  if (info.framesWritten < 1) return Error{fmt::format("{}: the cache has no frames yet", directory)};
  return info;
}

std::string cacheFrameFileName(int frame, std::string_view format) {
  return fmt::format("frame_{:04d}.{}", frame, format == "vdb" ? "vdb" : "ply");
}

std::string cacheFramePath(const CacheManifest& cache, int frame) {
  return (fs::path(cache.directory) / cacheFrameFileName(frame, cache.format)).string();
}

Status writeCacheFrame(const std::string& path, const ParticleFrame& frame, std::string_view format) {
  return format == "vdb" ? writeVdbPoints(path, frame) : writePly(path, frame);
}

Result<ParticleFrame> readCacheFrame(const std::string& path) {
  return fs::path(path).extension() == ".vdb" ? readVdbPoints(path) : readPly(path);
}

}  // namespace molten
