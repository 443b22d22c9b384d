#include "pipeline/render_cache.h"

#include <algorithm>
#include <cctype>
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
#include "pipeline/surface_preview.h"
#include "render/film.h"
#include "render/preview.h"
#include "material/material.h"
#include "scene/scene.h"
#include "vdb/vdb.h"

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

/// What the whole film shares, from every frame the cache holds: one framing box (so the camera
/// stands still, and frames rendered by separate calls match) and the attribute's range.
struct FilmExtent {
  Bounds framing;
  std::optional<ValueRange> range;  ///< none when no frame has particles
};

Result<FilmExtent> filmExtent(const CacheInfo& info, ColorAttribute attribute) {
  const std::size_t n = std::size_t(info.framesWritten);
  std::vector<std::optional<Bounds>> bounds(n);
  std::vector<std::optional<ValueRange>> ranges(n);
  std::vector<Status> status(n, okStatus());
  parallelFor(0, n, [&](std::size_t k) {
    const int f = int(k) + 1;
    auto frame = readCacheFrame(framePath(info, f));
    if (!frame) { status[k] = frame.error(); return; }
    if (frame->count == 0) return;  // says nothing about where the material goes
    auto b = frameBounds(frame.value());
    auto v = attributeValues(frame.value(), attribute);
    if (!b || !v) { status[k] = Error{fmt::format("{}: {}", framePath(info, f), (b ? v.error() : b.error()).message)}; return; }
    bounds[k] = b.value();
    ranges[k] = valueRange(v.value());
  }, 1);
  FilmExtent film{frameBounds(ParticleFrame{}).value(), std::nullopt};
  std::optional<Bounds> all;
  for (std::size_t k = 0; k < n; ++k) {  // folded in frame order
    if (!status[k]) return status[k].error();
    if (!bounds[k]) continue;
    all = all ? unite(*all, *bounds[k]) : *bounds[k];
    film.range = film.range ? ValueRange{std::min(film.range->min, ranges[k]->min), std::max(film.range->max, ranges[k]->max)}
                            : *ranges[k];
  }
  if (all) film.framing = *all;
  return film;
}

Result<PreviewSettings> settingsFor(const CacheInfo& info, const RenderOptions& options, bool thermal) {
  auto base = parsePreviewSettings(info.preview, info.manifest, "scene.output.preview",
                                   thermal ? ColorAttribute::Temperature : ColorAttribute::Age);
  if (!base) return base.error();
  auto s = applyOverrides(base.value(), options.overrides);
  if (!s) return s.error();
  s->film = options.film.has_value();
  // The film replaces whatever its path names: only an .mp4 name, so that a slip never puts the
  // film over a frame, the manifest or the checkpoint of a cache.
  if (s->film) {
    std::string ext = fs::path(*options.film).extension().string();
    std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return char(std::tolower(c)); });
    if (ext != ".mp4") return Error{fmt::format("--film {}: the film's file name must end in .mp4", *options.film)};
  }
  if (s->film && (s->width % 2 != 0 || s->height % 2 != 0))
    return Error{fmt::format("--film needs an even width and height (H.264 yuv420p), got {}x{}", s->width, s->height)};
  if (s->film && !programOnPath("ffmpeg")) return encoderMissing("ffmpeg");
  return s;
}

nlohmann::json manifestJson(const CacheInfo& info) {
  try {
    return readJsonFile(info.manifest);
  } catch (const std::exception&) {
    return nlohmann::json::object();  // readCacheManifest has read it already: a race, not an input error
  }
}

/// The scene that wrote the cache, as the manifest keeps it ("scene", after --set overrides), its
/// files found relative to the scene's directory as the run saw it ("scene_directory", absolute;
/// older caches: "scene_file", relative to the working directory).
Result<Scene> cachedScene(const CacheInfo& info, const nlohmann::json& manifest) {
  if (!manifest.contains("scene") || !manifest.contains("scene_file"))
    return Error{fmt::format("{} names no scene", info.manifest)};
  std::string file = manifest.value("scene_file", std::string());
  const std::string directory = manifest.value("scene_directory", std::string());
  std::error_code ec;
  if (!directory.empty() && fs::is_directory(directory, ec))
    file = (fs::path(directory) / fs::path(file).filename()).string();
  return parseScene(manifest["scene"], file);
}

nlohmann::json boundsJson(const Bounds& b) {
  return {b.min[0], b.min[1], b.min[2], b.max[0], b.max[1], b.max[2]};
}

/// Everything that shapes the pixels, for the job stamp.
nlohmann::json jobSettings(const PreviewSettings& s, const PreviewContext& context, bool world, bool surface) {
  nlohmann::json j = {{"attribute", colorAttributeName(s.attribute)}, {"width", s.width}, {"height", s.height},
                      {"radius", s.radius}, {"ground", s.ground}, {"framing", boundsJson(*context.framing)},
                      {"solidus", context.solidus}, {"world", world}, {"surface", surface}};
  if (const auto r = s.range ? s.range : context.range) j["range"] = {r->min, r->max};
  if (s.camera)
    j["camera"] = {s.camera->position[0], s.camera->position[1], s.camera->position[2], s.camera->lookAt[0],
                   s.camera->lookAt[1], s.camera->lookAt[2], s.camera->up[0], s.camera->up[1], s.camera->up[2],
                   s.camera->fovDegrees};
  return j;
}

struct RenderJob {
  const CacheInfo& info;
  const PreviewSettings& settings;
  const PreviewContext& context;
  const World& world;
  std::string out;
  bool surface = false;
};

Status renderFrame(const RenderJob& job, int f) {
  auto frame = readCacheFrame(framePath(job.info, f));
  if (!frame) return frame.error();
  const WorldFrame posed = job.world.at(job.info.frameTimes[std::size_t(f - 1)]);
  PreviewContext context = job.context;
  context.world = &posed;
  auto image = job.surface ? renderSurfacePreview(frame.value(), job.settings, context)
                           : renderPreview(frame.value(), job.settings, context);
  if (!image) return Error{fmt::format("{}: {}", framePath(job.info, f), image.error().message)};
  return writePng((fs::path(job.out) / previewFrameName(f)).string(), image.value());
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
  const nlohmann::json manifest = manifestJson(info.value());
  const bool thermal = manifest.contains("scene") && manifest["scene"].contains("thermal");
  auto settings = settingsFor(info.value(), options, thermal);
  if (!settings) return settings.error();
  if (options.surface && info->dimension != 3)
    return Error{fmt::format("{}: --surface needs a 3D cache (this one is {}D)", options.cache, info->dimension)};
  if (options.surface && !vdbAvailable()) return Error{vdbUnavailableMessage("molten render --surface")};
  const std::string out = options.outputDirectory.value_or((fs::path(options.cache) / "preview").string());
  std::error_code ec;
  fs::create_directories(out, ec);
  if (ec) return Error{fmt::format("{}: cannot create the output directory ({})", out, ec.message())};
  ThreadLimit limit(options.threads);
  RenderSummary summary{out, span.first, span.last, {}, {}};
  // The colliders and the material come from the cached scene; a cache moved away from its
  // scene's files renders without colliders rather than not at all.
  World world;
  double solidus = MaterialSettings{}.solidusTemperature;
  if (auto scene = cachedScene(info.value(), manifest)) {
    world = sceneWorld(scene.value());
    if (scene->thermal) solidus = sceneSolidus(scene.value());
  } else {
    summary.warning = fmt::format("colliders not drawn: {}", scene.error().message);
  }
  auto film = filmExtent(info.value(), settings->attribute);
  if (!film) return film.error();
  BackdropCache backdrop;  // one camera for the film: still colliders are drawn once
  const PreviewContext context{info->dimension, info->particleSpacing, film->framing, nullptr,
                               film->range,     solidus,               &backdrop};
  const RenderJob job{info.value(), settings.value(), context, world, out, options.surface};
  FrameJob frames;
  frames.first = span.first;
  frames.last = span.last;
  frames.stampFile = (fs::path(out) / "render_job.json").string();
  frames.settings = jobSettings(settings.value(), context, !world.empty(), options.surface);
  frames.force = options.force;
  frames.input = [&](int f) { return framePath(info.value(), f); };
  frames.outputs = [&](int f) { return std::vector<std::string>{(fs::path(out) / previewFrameName(f)).string()}; };
  frames.make = [&](int f) { return renderFrame(job, f); };
  frames.progress = options.progress;
  auto done = runFrameJob(frames);
  if (!done) return done.error();
  summary.rendered = done->made;
  summary.skipped = done->skipped;
  if (options.film) {
    auto encoded = encodeFilm({out, span.first, span.last - span.first + 1, info->fps, settings->width,
                               settings->height, *options.film, (fs::path(out) / "ffmpeg.log").string()});
    if (!encoded) return encoded.error();
    summary.film = encoded.value();
  }
  return summary;
}

}  // namespace molten
