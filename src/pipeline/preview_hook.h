#pragma once
// The seam between a run and the preview renderer: one PreviewSession per run renders each cache
// frame to PNG and encodes a film at the end.
#include <memory>
#include <string>

#include "core/result.h"
#include "io/ply.h"
#include "scene/scene.h"

namespace molten {

class PreviewSession {
 public:
  virtual ~PreviewSession() = default;
  virtual Status addFrame(int frame, const ParticleFrame& particles) = 0;
  /// A resumed run: frames 1..frames were rendered by an earlier session and belong in the film.
  virtual void continueAfter(int frames) = 0;
  /// Encodes the film; returns its path.
  virtual Result<std::string> finish(double fps) = 0;
};

/// Validates the scene's preview settings (output.preview), writing nothing.
Status checkPreviewSettings(const Scene& scene);
/// Validates the scene's preview settings and prepares <dir>/preview/.
Result<std::unique_ptr<PreviewSession>> makePreviewSession(const Scene& scene, const std::string& directory);

}  // namespace molten
