#include "pipeline/probe.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include <fmt/format.h>

#include "pipeline/cache_frames.h"
#include "pipeline/render_cache.h"

namespace molten {
namespace {

constexpr const char* kAxisNames = "xyz";

/// The x, y, z columns of a frame; an error naming the file if one is missing or short.
Result<std::array<const PlyColumn*, 3>> positionColumns(const ParticleFrame& frame, const std::string& path) {
  std::array<const PlyColumn*, 3> xyz{};
  for (int k = 0; k < 3; ++k) {
    xyz[k] = frame.column(std::string(1, kAxisNames[k]));
    if (!xyz[k] || xyz[k]->integer || xyz[k]->values.size() != frame.count)
      return Error{fmt::format("{}: no float column {} with one value per particle", path, kAxisNames[k])};
  }
  return xyz;
}

Status checkOptions(const ProbeOptions& o, int dimension) {
  if (!(o.quantile > 0.0 && o.quantile <= 1.0))
    return Error{fmt::format("--quantile {}: must be in (0, 1]", o.quantile)};
  if (!o.radial && (o.axis < 0 || o.axis >= dimension))
    return Error{fmt::format("--axis {}: the cache is {}D (axes {})", o.axis >= 0 && o.axis < 3 ? kAxisNames[o.axis] : '?',
                             dimension, dimension == 2 ? "x, y" : "x, y, z")};
  if (!o.center.empty() && !o.radial) return Error{"--center: only with --radial"};
  if (!o.center.empty() && int(o.center.size()) != dimension && int(o.center.size()) != dimension - 1)
    return Error{fmt::format("--center: give {} or {} numbers for a {}D cache, not {}", dimension - 1, dimension,
                             dimension, o.center.size())};
  return okStatus();
}

/// Centroid of a frame's horizontal coordinates (every axis but the last).
std::array<double, 3> horizontalCentroid(const std::array<const PlyColumn*, 3>& xyz, std::size_t n, int dimension) {
  std::array<double, 3> c{};
  for (int k = 0; k + 1 < dimension; ++k) {
    double sum = 0.0;
    for (float v : xyz[k]->values) sum += v;
    c[k] = n ? sum / double(n) : 0.0;
  }
  return c;
}

/// Per-particle values whose quantile is the front: a coordinate, or the horizontal distance.
std::vector<double> frontValues(const std::array<const PlyColumn*, 3>& xyz, std::size_t n, int dimension,
                                const ProbeOptions& o, const std::array<double, 3>& centre) {
  std::vector<double> values(n);
  for (std::size_t i = 0; i < n; ++i) {
    if (!o.radial) {
      values[i] = xyz[o.axis]->values[i];
      continue;
    }
    double r2 = 0.0;
    for (int k = 0; k + 1 < dimension; ++k) r2 += std::pow(double(xyz[k]->values[i]) - centre[k], 2);
    values[i] = std::sqrt(r2);
  }
  return values;
}

}  // namespace

double nearestRankQuantile(std::vector<double>& values, double quantile) {
  if (values.empty()) return std::numeric_limits<double>::quiet_NaN();
  const double rank = std::ceil(quantile * double(values.size()));
  const std::size_t k = std::size_t(std::clamp(rank, 1.0, double(values.size()))) - 1;
  std::nth_element(values.begin(), values.begin() + std::ptrdiff_t(k), values.end());
  return values[k];
}

Result<ProbeResult> probeCache(const ProbeOptions& options) {
  auto cache = readCacheManifest(options.cache);
  if (!cache) return cache.error();
  ProbeResult result;
  result.dimension = cache->dimension;
  if (Status s = checkOptions(options, cache->dimension); !s) return s.error();
  FrameSpan span{1, cache->framesWritten};
  if (options.frames) {
    auto parsed = parseFrameSpan(*options.frames, cache->framesWritten);
    if (!parsed) return parsed.error();
    span = parsed.value();
  }
  for (std::size_t k = 0; k < options.center.size(); ++k) result.center[k] = options.center[k];
  for (int f = span.first; f <= span.last; ++f) {
    const std::string path = cacheFramePath(cache.value(), f);
    auto frame = readCacheFrame(path);
    if (!frame) return frame.error();
    auto xyz = positionColumns(frame.value(), path);
    if (!xyz) return xyz.error();
    const std::size_t n = frame->count;
    if (options.radial && options.center.empty() && result.rows.empty())
      result.center = horizontalCentroid(xyz.value(), n, cache->dimension);
    std::vector<double> values = frontValues(xyz.value(), n, cache->dimension, options, result.center);
    result.rows.push_back({f, cache->frameTimes[std::size_t(f - 1)], n, nearestRankQuantile(values, options.quantile)});
  }
  return result;
}

std::string formatProbe(const ProbeResult& result, const ProbeOptions& options, bool csv) {
  const std::string front = options.radial ? "front_r_m" : fmt::format("front_{}_m", kAxisNames[options.axis]);
  std::string out;
  if (csv) {
    out = fmt::format("frame,time_s,particles,{}\n", front);
    for (const ProbeRow& r : result.rows)
      out += std::isfinite(r.front) ? fmt::format("{},{},{},{}\n", r.frame, r.time, r.particles, r.front)
                                    : fmt::format("{},{},{},\n", r.frame, r.time, r.particles);
    return out;
  }
  if (options.radial) {
    out = fmt::format("# radial front about ({:.4f}", result.center[0]);
    if (result.dimension == 3) out += fmt::format(", {:.4f}", result.center[1]);
    out += ")";
  } else {
    out = fmt::format("# front along {}", kAxisNames[options.axis]);
  }
  out += options.quantile < 1.0 ? fmt::format(", quantile {}\n", options.quantile) : ", max\n";
  out += fmt::format("{:>6} {:>10} {:>10} {:>12}\n", "frame", "time_s", "particles", front);
  for (const ProbeRow& r : result.rows)
    out += fmt::format("{:>6} {:>10.4f} {:>10} {:>12}\n", r.frame, r.time, r.particles,
                       std::isfinite(r.front) ? fmt::format("{:.5f}", r.front) : std::string("-"));
  return out;
}

}  // namespace molten
