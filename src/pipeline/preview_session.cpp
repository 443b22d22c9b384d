// The preview hook of a run: each cache frame rendered to <dir>/preview/frame_NNNN.png, and at
// the end <dir>/preview.mp4.
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <optional>
#include <stdexcept>
#include <system_error>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "io/atomic_file.h"
#include "io/strict_json.h"

#include "pipeline/preview_hook.h"
#include "pipeline/preview_world.h"
#include "render/film.h"
#include "render/preview.h"

namespace molten {
namespace fs = std::filesystem;
namespace {

constexpr const char* kFramingFile = "framing.json";

nlohmann::json boundsToJson(const Bounds& b) { return {b.min[0], b.min[1], b.min[2], b.max[0], b.max[1], b.max[2]}; }

Bounds boundsFromJson(const nlohmann::json& j) {
  if (!j.is_array() || j.size() != 6) throw std::runtime_error("expected 6 numbers per box");
  Bounds b;
  for (int k = 0; k < 3; ++k) {
    b.min[k] = j.at(std::size_t(k)).get<double>();
    b.max[k] = j.at(std::size_t(k + 3)).get<double>();
  }
  return b;
}

/// Box colliders with inside = true (tanks) bound where the material can spread: framing the film
/// on them from the start keeps its camera still.
std::optional<Bounds> containerBounds(const Scene& scene) {
  std::optional<Bounds> box;
  for (const ColliderDesc& c : scene.colliders) {
    if (c.shape != ColliderShape::Box || !c.inside) continue;
    const Vec3 center{{c.point[0], c.point[1], c.point[2]}};
    const Vec3 half{{c.halfExtents[0], c.halfExtents[1], c.halfExtents[2]}};
    const Bounds b{center - half, center + half};
    box = box ? unite(*box, b) : b;
  }
  return box;
}

class FramePreviewSession final : public PreviewSession {
 public:
  FramePreviewSession(const Scene& scene, PreviewSettings settings, std::string directory)
      : settings_(std::move(settings)),
        context_{scene.dimension, scene.particleSpacing, std::nullopt, nullptr,
                 physicalRange(scene, settings_.attribute), sceneSolidus(scene)},
        world_(sceneWorld(scene)),
        fps_(scene.time.fps),
        directory_(std::move(directory)),
        frameDirectory_((fs::path(directory_) / "preview").string()),
        sceneFile_(scene.file),
        container_(containerBounds(scene)) {
    context_.backdrop = &backdrop_;
  }

  Status addFrame(int frame, const ParticleFrame& particles) override {
    if (resumed_) {
      resumed_ = false;
      if (Status s = restoreFraming(); !s) return fail(frame, s.error());
    }
    // An empty frame (a nozzle not yet flowing) says nothing about where the material will be.
    if (particles.count > 0) {
      auto bounds = frameBounds(particles);
      if (!bounds) return fail(frame, bounds.error());
      if (!framing_) framing_.emplace(initialFraming(bounds.value()));
      context_.framing = framing_->update(bounds.value());
    }
    const WorldFrame world = world_.at(frameTime(particles, frame, fps_));
    context_.world = &world;
    auto image = renderPreview(particles, settings_, context_);
    context_.world = nullptr;
    if (!image) return fail(frame, image.error());
    if (Status s = writePng((fs::path(frameDirectory_) / previewFrameName(frame)).string(), image.value()); !s)
      return s.error();
    if (Status s = saveFraming(); !s) return s.error();
    if (count_ == 0) first_ = frame;
    count_ = frame - first_ + 1;
    return okStatus();
  }

  void continueAfter(int frames) override {
    if (frames <= 0) return;
    first_ = 1;
    count_ = frames;
    resumed_ = true;
  }

  Result<std::string> finish(double fps) override {
    if (!settings_.film || count_ == 0) return std::string();
    return encodeFilm({frameDirectory_, first_, count_, fps, settings_.width, settings_.height,
                       (fs::path(directory_) / "preview.mp4").string(),
                       (fs::path(frameDirectory_) / "ffmpeg.log").string()});
  }

 private:
  /// The tank's floor plan with the first frame's heights (z up in 3D, y up in 2D): flows spread
  /// sideways within a tank far more often than they climb it, and a taller tank would leave the
  /// material small in the frame.
  Bounds initialFraming(const Bounds& first) const {
    if (!container_) return first;
    const int up = context_.dimension == 2 ? 1 : 2;
    Bounds plan = *container_;
    plan.min[up] = first.min[up];
    plan.max[up] = first.max[up];
    return unite(plan, first);
  }

  /// The framing is the one state a film carries from frame to frame; it is saved with every
  /// frame so that a resumed run frames as the uninterrupted one. Saved after the frame's PNG and
  /// before the run's checkpoint, it may be one frame ahead of the checkpoint; updating with that
  /// frame's bounds again changes nothing (a union, and a box that already contains them).
  std::string framingFile() const { return (fs::path(frameDirectory_) / kFramingFile).string(); }

  Status saveFraming() const {
    if (!framing_ || !framing_->seen() || !framing_->box()) return okStatus();
    const nlohmann::json state = {{"seen", boundsToJson(*framing_->seen())}, {"box", boundsToJson(*framing_->box())}};
    return writeFileAtomic(framingFile(), state.dump() + "\n");
  }

  /// A run that had no preview before its interruption has no framing to continue: it starts afresh.
  Status restoreFraming() {
    if (!fs::exists(framingFile())) return okStatus();
    try {
      const nlohmann::json state = readJsonFile(framingFile());
      framing_.emplace(boundsFromJson(state.at("seen")), boundsFromJson(state.at("box")));
      context_.framing = *framing_->box();
      return okStatus();
    } catch (const std::exception& e) {
      return Error{fmt::format("{}: cannot continue the film's framing ({})", framingFile(), e.what())};
    }
  }

  Error fail(int frame, const Error& e) const {
    return Error{fmt::format("{}: output.preview: frame {}: {}", sceneFile_, frame, e.message)};
  }

  PreviewSettings settings_;
  PreviewContext context_;
  World world_;
  double fps_;
  std::string directory_, frameDirectory_, sceneFile_;
  std::optional<Bounds> container_;
  std::optional<FramingTracker> framing_;
  BackdropCache backdrop_;  ///< the world behind the particles, redrawn only when the view moves
  bool resumed_ = false;  ///< continueAfter() was called: restore the framing at the first frame
  int first_ = 0, count_ = 0;
};

/// Checks that need the scene, not just the preview object.
Status checkForScene(const Scene& scene, const PreviewSettings& s) {
  if (scene.dimension == 2 && s.camera)
    return Error{fmt::format("{}: output.preview.camera: 2D previews are an orthographic view of the x-y plane, "
                             "framed automatically; remove the camera", scene.file)};
  // Fail before simulating, not after: the film is encoded only at the end of the run.
  if (s.film && !programOnPath("ffmpeg"))
    return Error{fmt::format("{}: output.preview.film: {} (or set output.preview.film to false)", scene.file,
                             encoderMissing("ffmpeg").message)};
  return okStatus();
}

}  // namespace

Status checkPreviewSettings(const Scene& scene) {
  auto settings = parsePreviewSettings(scene.output.previewJson, scene.file);
  if (!settings) return settings.error();
  return checkForScene(scene, settings.value());
}

Result<std::unique_ptr<PreviewSession>> makePreviewSession(const Scene& scene, const std::string& directory) {
  auto settings = parsePreviewSettings(scene.output.previewJson, scene.file, "output.preview",
                                      scene.thermal ? ColorAttribute::Temperature : ColorAttribute::Age);
  if (!settings) return settings.error();
  if (Status s = checkForScene(scene, settings.value()); !s) return s.error();
  const fs::path frames = fs::path(directory) / "preview";
  std::error_code ec;
  fs::create_directories(frames, ec);
  if (ec) return Error{fmt::format("{}: cannot create the preview directory ({})", frames.string(), ec.message())};
  return std::unique_ptr<PreviewSession>(std::make_unique<FramePreviewSession>(scene, std::move(settings.value()), directory));
}

}  // namespace molten
