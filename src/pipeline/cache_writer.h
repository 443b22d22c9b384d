#pragma once
// A run's output off its critical path: the run's thread copies a frame's particles (and, when
// one is due, the checkpoint bytes) and goes on simulating while one background thread writes
// them. Per frame, in this order, each file atomically: the frame file, the preview PNG, the
// manifest listing the frame, the checkpoint. So the manifest lists only frames on disk and the
// checkpoint never runs ahead of the manifest (docs/reliability.md).
#include <condition_variable>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>

#include <nlohmann/json.hpp>

#include "core/result.h"
#include "io/ply.h"

namespace molten {

class PreviewSession;

/// manifest.json of a run: the JSON and where it goes.
struct ManifestFile {
  nlohmann::json json;
  std::string path;
  Status write() const;
};

/// One frame's output, captured on the run's thread.
struct FrameOutput {
  int frame = 0;
  ParticleFrame particles;   ///< the frame file's columns, and the preview's input
  nlohmann::json entry;      ///< its manifest entry (the writer adds "file")
  std::string checkpoint;    ///< a finished checkpoint under its temporary name, or empty: none due
};

/// Seconds the writer's thread spent, by output.
struct CacheWriterTimes {
  double frames = 0.0, previews = 0.0, manifests = 0.0, checkpoints = 0.0;
  int checkpointCount = 0;
  double lastCheckpoint = 0.0;  ///< the latest checkpoint write
};

/// The background writer of one run. At most one frame is in its hands: submit waits for the
/// previous frame first, so a run holds one frame's copies at a time, as when it wrote in line.
/// The first error stops it: later frames are dropped and every call returns that error.
class CacheWriter {
 public:
  /// manifest and preview (may be null) belong to the writer until finish() returns;
  /// checkpointFrame: the frame of the checkpoint already on disk (a resumed run's), or 0.
  CacheWriter(std::string directory, std::string format, PreviewSession* preview, ManifestFile& manifest,
              int checkpointFrame);
  ~CacheWriter();
  CacheWriter(const CacheWriter&) = delete;
  CacheWriter& operator=(const CacheWriter&) = delete;

  /// Waits until the previous frame is written; its error, if it failed.
  Status waitIdle();
  /// Hands a frame over (call waitIdle first; an error there means the frame must not be sent).
  void submit(FrameOutput frame);
  /// Waits for everything handed over and stops the thread; the first error, if any.
  Status finish();

  /// The last frame listed in the manifest, and the last one with a checkpoint on disk (the
  /// checkpoint the run resumed from, or 0). Read them after waitIdle or finish.
  int framesWritten() const;
  int checkpointFrame() const;
  /// The run's checkpoint file. A due checkpoint is streamed to its temporaryPath on the run's
  /// thread (FrameOutput::checkpoint); the writer renames it over this path once the frame's file
  /// and manifest entry are on disk, so a checkpoint never covers a frame that is not written.
  std::string checkpointPath() const;
  CacheWriterTimes times() const;

 private:
  void work();
  Status write(FrameOutput& frame);

  std::string directory_, format_;
  PreviewSession* preview_;
  ManifestFile& manifest_;
  mutable std::mutex mutex_;
  std::condition_variable changed_;
  std::optional<FrameOutput> pending_;
  bool busy_ = false, stopping_ = false;
  std::optional<Error> error_;
  int framesWritten_ = 0, checkpointFrame_ = 0;
  CacheWriterTimes times_;
  std::thread thread_;
};

/// Which frames get a checkpoint. every > 0: the frames that are multiples of it. every == 0
/// (auto): a frame once the run has spent 1 / kShare times the last checkpoint's cost since it
/// (so checkpoints take about kShare of the run, and an interruption loses at most that much
/// work), and the run's first frame, which measures the cost. The run's last frame (complete or
/// interrupted) always gets one. Results never depend on it, only which frames are resumable.
class CheckpointSchedule {
 public:
  static constexpr double kShare = 0.025;
  explicit CheckpointSchedule(int every) : every_(every) {}
  bool due(int frame, bool last) const;
  /// Seconds of the run (simulation and output) since the last checkpoint grew by this much.
  void ran(double seconds) { since_ += seconds; }
  /// A checkpoint was taken, its copy costing this much on the run's thread; then its write.
  void checkpointed(double copySeconds) {
    cost_ = copySeconds;
    since_ = 0.0;
  }
  void written(double writeSeconds) { cost_ += writeSeconds; }

 private:
  int every_;
  double since_ = 0.0, cost_ = -1.0;
};

}  // namespace molten
