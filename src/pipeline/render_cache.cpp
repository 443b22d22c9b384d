#include "pipeline/render_cache.h"

#include <charconv>
#include <filesystem>
#include <system_error>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "core/parallel.h"
#include "io/ply.h"
#include "io/strict_json.h"
#include "pipeline/cache_frames.h"
#include "pipeline/preview_world.h"
#include "pipeline/run.h"
#include "render/film.h"
#include "render/preview.h"
#include "scene/scene.h"

namespace molten {
namespace fs = std::filesystem;
namespace {

using CacheInfo = CacheManifest;  // what `molten render` needs from a cache's manifest.json
Result<CacheInfo> readCacheInfo(const std::string& directory) { return readCacheManifest(directory); }

std::optional<int> wholeNumber(const std::string& s) {
  int v = 0;
  const auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
  if (ec != std::errc() || end != s.data() + s.size()) return std::nullopt;
  return v;
}

std::string framePath(const CacheInfo& info, int frame) { return cacheFramePath(info, frame); }

/// One box for the whole sequence, so the camera stands still through the film.
Result<Bounds> sequenceBounds(const CacheInfo& info, FrameSpan span) {
  std::optional<Bounds> all;
  for (int f = span.first; f <= span.last; ++f) {
    auto frame = readCacheFrame(framePath(info, f));
    if (!frame) return frame.error();
    if (frame->count == 0) continue;  // says nothing about where the material goes
    auto b = frameBounds(frame.value());
    if (!b) return Error{fmt::format("{}: {}", framePath(info, f), b.error().message)};
    all = all ? unite(*all, b.value()) : b.value();
  }
  return all ? *all : frameBounds(ParticleFrame{}).value();
}

Result<PreviewSettings> settingsFor(const CacheInfo& info, const RenderOptions& options) {
  auto base = parsePreviewSettings(info.preview, info.manifest, "scene.output.preview");
  if (!base) return base.error();
  auto s = applyOverrides(base.value(), options.overrides);
  if (!s) return s.error();
  s->film = options.film.has_value();
  if (s->film && (s->width % 2 != 0 || s->height % 2 != 0))
    return Error{fmt::format("--film needs an even width and height (H.264 yuv420p), got {}x{}", s->width, s->height)};
  if (s->film && !programOnPath("ffmpeg")) return encoderMissing("ffmpeg");
  return s;
}

/// The scene that wrote the cache, as the manifest keeps it ("scene", after --set overrides), its
/// files found relative to "scene_file" as the run saw it.
Result<Scene> cachedScene(const CacheInfo& info) {
  nlohmann::json m;
  try {
    m = readJsonFile(info.manifest);
  } catch (const std::exception& e) {
    return Error{e.what()};
  }
  if (!m.contains("scene") || !m.contains("scene_file")) return Error{fmt::format("{} names no scene", info.manifest)};
  return parseScene(m["scene"], m.value("scene_file", std::string()));
}

Status renderFrames(const CacheInfo& info, const PreviewSettings& settings, FrameSpan span, const std::string& out,
                    const World& world) {
  auto framing = sequenceBounds(info, span);
  if (!framing) return framing.error();
  PreviewContext context{info.dimension, info.particleSpacing, framing.value(), nullptr};
  for (int f = span.first; f <= span.last; ++f) {
    auto frame = readCacheFrame(framePath(info, f));
    if (!frame) return frame.error();
    const WorldFrame posed = world.at(info.frameTimes[std::size_t(f - 1)]);
    context.world = &posed;
    auto image = renderPreview(frame.value(), settings, context);
    if (!image) return Error{fmt::format("{}: {}", framePath(info, f), image.error().message)};
    if (Status s = writePng((fs::path(out) / previewFrameName(f)).string(), image.value()); !s) return s;
  }
  return okStatus();
}

}  // namespace

Result<FrameSpan> parseFrameSpan(const std::string& spec, int framesWritten) {
  const auto bad = [&](const std::string& why) { return Error{fmt::format("--frames {}: {}", spec, why)}; };
  const std::size_t colon = spec.find(':');
  const std::string left = spec.substr(0, colon);
  const std::string right = colon == std::string::npos ? left : spec.substr(colon + 1);
  const auto first = left.empty() ? std::optional<int>(1) : wholeNumber(left);
  const auto last = right.empty() ? std::optional<int>(framesWritten) : wholeNumber(right);
  if (!first || !last) return bad("expected A:B, A:, :B or A with frame numbers");
  if (*first < 1 || *last > framesWritten || *first > *last)
    return bad(fmt::format("the cache has frames 1..{} (and A <= B)", framesWritten));
  return FrameSpan{*first, *last};
}

Result<RenderSummary> renderCache(const RenderOptions& options) {
  auto info = readCacheInfo(options.cache);
  if (!info) return info.error();
  FrameSpan span{1, info->framesWritten};
  if (options.frames) {
    auto parsed = parseFrameSpan(*options.frames, info->framesWritten);
    if (!parsed) return parsed.error();
    span = parsed.value();
  }
  auto settings = settingsFor(info.value(), options);
  if (!settings) return settings.error();
  const std::string out = options.outputDirectory.value_or((fs::path(options.cache) / "preview").string());
  std::error_code ec;
  fs::create_directories(out, ec);
  if (ec) return Error{fmt::format("{}: cannot create the output directory ({})", out, ec.message())};
  ThreadLimit limit(options.threads);
  RenderSummary summary{out, span.first, span.last, {}, {}};
  // The colliders come from the cached scene; a cache moved away from its scene's files renders
  // without them rather than not at all.
  World world;
  if (auto scene = cachedScene(info.value())) world = sceneWorld(scene.value());
  else summary.warning = fmt::format("colliders not drawn: {}", scene.error().message);
  if (Status s = renderFrames(info.value(), settings.value(), span, out, world); !s) return s.error();
  if (options.film) {
    auto film = encodeFilm({out, span.first, span.last - span.first + 1, info->fps, settings->width,
                            settings->height, *options.film, (fs::path(out) / "ffmpeg.log").string()});
    if (!film) return film.error();
    summary.film = film.value();
  }
  return summary;
}

}  // namespace molten
