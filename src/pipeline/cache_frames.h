#pragma once
// Frames of a cache directory in either format: PLY ("output": {"format": "ply"}, the default)
// or VDB points ("format": "vdb", needs OpenVDB). The manifest says which; readers of a cache
// (`molten info`, `molten render`, `molten mesh`) go through here and so read both.
#include <string>
#include <string_view>
#include <vector>

#include <nlohmann/json.hpp>

#include "core/result.h"
#include "io/ply.h"

namespace molten {

/// What the cache readers need from a cache's manifest.json.
struct CacheManifest {
  std::string directory, manifest;  ///< the cache directory and its manifest.json
  int dimension = 3;
  double particleSpacing = 0.05;    ///< m, the cached scene's particle_spacing
  double fps = 24.0;
  int framesWritten = 0;
  std::vector<double> frameTimes;   ///< s, frames[k].time of frames 1..framesWritten (else k / fps)
  std::string format = "ply";       ///< "ply" or "vdb"
  nlohmann::json preview;           ///< the cached scene's output.preview (null if none)
};

/// Reads DIR/manifest.json; an error if it is missing, unreadable or lists no frames yet.
Result<CacheManifest> readCacheManifest(const std::string& directory);

/// Name of frame k's file in a cache of the given format: frame_0003.ply or frame_0003.vdb.
std::string cacheFrameFileName(int frame, std::string_view format);
std::string cacheFramePath(const CacheManifest& cache, int frame);

/// Writes a frame atomically in the given format.
Status writeCacheFrame(const std::string& path, const ParticleFrame& frame, std::string_view format);
/// Reads a frame of either format, chosen by the file's extension (.vdb or anything else: PLY).
Result<ParticleFrame> readCacheFrame(const std::string& path);

}  // namespace molten
