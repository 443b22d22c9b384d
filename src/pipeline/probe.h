#pragma once
// `molten probe`: the front of a release in every frame of a cache (docs/sph.md, "Reading a front
// from the cache"). Along an axis the front is the largest coordinate; radial, the largest
// horizontal distance from a centre (horizontal: every axis but the last, which is up). A quantile
// below 1 ignores stray particles.
#include <array>
#include <optional>
#include <string>
#include <vector>

#include "core/result.h"

namespace molten {

struct ProbeOptions {
  std::string cache;                            ///< directory with manifest.json and the frames
  int axis = 0;                                 ///< front along this axis (0 x, 1 y, 2 z); not radial
  bool radial = false;                          ///< front = horizontal distance from `center`
  std::vector<double> center;                   ///< m: D or D - 1 numbers (only horizontal ones count);
                                                ///< empty: the centroid of the first frame probed
  double quantile = 1.0;                        ///< (0, 1]: nearest-rank quantile of the values; 1: max
  std::optional<std::string> frames;            ///< "A:B", "A:", ":B" or "A" (default: all written)
};

struct ProbeRow {
  int frame = 0;
  double time = 0.0;        ///< s, from the manifest
  std::size_t particles = 0;
  double front = 0.0;       ///< m; NaN for a frame without particles
};

struct ProbeResult {
  int dimension = 3;
  std::array<double, 3> center{};  ///< radial only: the centre used (horizontal components)
  std::vector<ProbeRow> rows;
};

/// Nearest-rank quantile: the smallest value with at least q n values <= it (q = 1: the max).
/// NaN for no values. Reorders `values`.
double nearestRankQuantile(std::vector<double>& values, double quantile);

/// Reads the cache's manifest and frames (PLY or VDB, pipeline/cache_frames.h) and measures the
/// front per frame. Errors name the directory, the file or the option.
Result<ProbeResult> probeCache(const ProbeOptions& options);

/// An aligned table (with a header line), or CSV (a header row, then one row per frame).
std::string formatProbe(const ProbeResult& result, const ProbeOptions& options, bool csv);

}  // namespace molten
