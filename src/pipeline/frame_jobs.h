#pragma once
// The frame loop of `molten render` and `molten mesh`: frames in parallel through the parallel
// seam, progress with an ETA after each, and frames already made by the same job skipped. A job
// stamp (a small JSON file beside the outputs) names the settings that shaped them and the frames
// made under them; a frame is skipped when the stamp's settings are the job's, the frame is in
// it, and its outputs are no older than its cache frame.
#include <functional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "core/result.h"

namespace molten {

struct FrameJobProgress {
  int frame = 0;                 ///< the frame just finished
  int done = 0, total = 0;       ///< frames finished (made or skipped) of the job's
  int skipped = 0;               ///< of them, already made by an earlier call
  double elapsedSeconds = 0.0, etaSeconds = 0.0;
};

using FrameJobSink = std::function<void(const FrameJobProgress&)>;

struct FrameJob {
  int first = 1, last = 1;       ///< inclusive
  std::string stampFile;         ///< e.g. DIR/render_job.json
  nlohmann::json settings;       ///< what shapes every output; another value redoes every frame
  bool force = false;            ///< redo every frame
  /// The input whose change redoes a frame (the cache frame), and the frame's outputs.
  std::function<std::string(int)> input;
  std::function<std::vector<std::string>(int)> outputs;
  std::function<Status(int)> make;  ///< makes frame f's outputs (called concurrently)
  FrameJobSink progress;         ///< called from one thread at a time, in completion order
};

struct FrameJobSummary {
  int made = 0, skipped = 0;
  double wallSeconds = 0.0;
};

/// Runs the job. On errors, the first failing frame's (by number) is returned; frames finished
/// before it are kept and recorded in the stamp.
Result<FrameJobSummary> runFrameJob(const FrameJob& job);

}  // namespace molten
