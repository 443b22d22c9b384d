#pragma once
// `molten render`: preview PNGs (and optionally a film) from a cache directory written by a run.
#include <optional>
#include <string>

#include "core/result.h"
#include "pipeline/frame_jobs.h"
#include "render/preview_settings.h"

namespace molten {

struct RenderOptions {
  std::string cache;                          ///< directory with manifest.json and frame_NNNN.ply
  std::optional<std::string> outputDirectory; ///< default: <cache>/preview
  PreviewOverrides overrides;                 ///< on top of the cached scene's output.preview
  std::optional<std::string> film;            ///< .mp4 to encode at the cache's fps
  std::optional<std::string> frames;          ///< "A:B", "A:", ":B" or "A" (default: all written)
  int threads = 0;                            ///< 0: all hardware threads
  bool force = false;                         ///< redo frames this job already rendered
  bool surface = false;                       ///< draw each frame's OpenVDB surface, not spheres (3D; needs OpenVDB)
  FrameJobSink progress;                      ///< after each frame (from one thread at a time)
};

struct RenderSummary {
  std::string directory;          ///< where the PNGs went
  int firstFrame = 0, lastFrame = 0;
  std::string film;               ///< path of the film, if one was asked for
  std::string warning;            ///< non-empty: what could not be drawn, and why
  int rendered = 0, skipped = 0;  ///< frames drawn now, and frames already drawn by this job
};

struct FrameSpan {
  int first = 1, last = 1;  ///< inclusive
};

/// Parses "A:B", "A:", ":B" or "A" against frames 1..framesWritten.
Result<FrameSpan> parseFrameSpan(const std::string& spec, int framesWritten);

Result<RenderSummary> renderCache(const RenderOptions& options);

}  // namespace molten
