// The preview hook of a run: each cache frame rendered to <dir>/preview/frame_NNNN.png, and at
// the end <dir>/preview.mp4.
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <optional>
#include <system_error>

#include <fmt/format.h>

#include "pipeline/preview_hook.h"
#include "pipeline/preview_world.h"
#include "render/film.h"
#include "render/preview.h"

namespace molten {
namespace fs = std::filesystem;
namespace {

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
        container_(containerBounds(scene)) {}

  Status addFrame(int frame, const ParticleFrame& particles) override {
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
    if (count_ == 0) first_ = frame;
    count_ = frame - first_ + 1;
    return okStatus();
  }

  void continueAfter(int frames) override {
    if (frames <= 0) return;
    first_ = 1;
    count_ = frames;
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
