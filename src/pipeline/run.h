#pragma once
// Running a scene to a cache directory: frames as PLY, a manifest.json rewritten after every frame,
// progress reports, cooperative stop (Ctrl-C) after the current frame.
#include <atomic>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "core/result.h"
#include "scene/scene.h"

namespace molten {

struct RunOptions {
  std::optional<std::string> outputDirectory;  ///< overrides output.directory
  std::optional<int> frames;                   ///< overrides time.frames
  int threads = 0;                             ///< 0: all hardware threads
  bool preview = false;                        ///< force preview frames and film on
  bool resume = false;                         ///< continue a cache from its checkpoint
  bool resumeChanged = false;                  ///< allow resuming with a changed scene (e.g. substeps)
  bool overwrite = false;                      ///< replace a cache already in the directory
  bool strict = false;                         ///< warnings (checkRun) are errors
  std::optional<int> checkpointEvery;          ///< overrides output.checkpoint_every (0: auto)
  std::vector<std::string> overrides;          ///< the --set assignments, recorded in the manifest
  const std::atomic<bool>* stop = nullptr;     ///< set asynchronously to stop after a frame
  /// Told each of checkRun's warnings before the first frame (they are in RunSummary::warnings too).
  std::function<void(const std::string&)> warning;
};

struct RunProgress {
  int frame = 0, frames = 0;
  std::size_t particles = 0;
  double stepsPerSecond = 0.0;
  double elapsedSeconds = 0.0, etaSeconds = 0.0;
  double meanNeighbors = 0.0, maxSpeed = 0.0;
  // SPH (zero for other models): the frame's CFL sub-steps, solver iterations per sub-step and
  // the worst density error
  int subSteps = 0;
  double pressureIterations = 0.0, viscosityIterations = 0.0;
  double maxDensityError = 0.0;
  // The flow (Simulation::flowReport): front distance (m), solid fraction, emitted volume against
  // the volume asked for (m^3), and which emitters fall behind ("" when none)
  double front = 0.0, solidFraction = 0.0, emittedVolume = 0.0, requestedVolume = 0.0;
  bool thermal = false;
  std::string shortfall;
};

struct RunSummary {
  std::string directory;
  int framesWritten = 0;
  int checkpointFrame = 0;  ///< the frame `--resume` continues from (0: none)
  long steps = 0;
  std::size_t particles = 0;
  double wallSeconds = 0.0;
  double outputSeconds = 0.0;  ///< of wallSeconds, the run's thread copying frames and waiting for the writer
  std::string status;  ///< "complete", "interrupted" or "diverged"
  std::string message; ///< for interrupted/diverged runs: what happened and how to continue
  std::string film;    ///< path of the preview film, if any
  std::vector<std::string> warnings;  ///< checkRun's, one line each
};

using ProgressSink = std::function<void(const RunProgress&)>;

/// Everything a run checks before its first step, writing nothing (`molten validate` calls it
/// too): the output format, the preview settings, the particle budget at the run's frame count.
/// Returns the warnings (fill points inside solid colliders), or an error for them under strict.
Result<std::vector<std::string>> checkRun(const Scene& scene, const RunOptions& options);

/// Runs the scene. Errors (unwritable output, encoder failure) come back as Error; a diverging
/// or interrupted run is a RunSummary with its status, every frame already written kept.
Result<RunSummary> runScene(const Scene& scene, const RunOptions& options, const ProgressSink& progress);

/// Summary of a cache directory (manifest and first/last frame), for `molten info`.
Result<std::string> describeCache(const std::string& directory);

/// Name of frame k's file in a cache directory.
std::string frameFileName(int frame);

}  // namespace molten
