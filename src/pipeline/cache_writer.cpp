#include "pipeline/cache_writer.h"

#include <pthread.h>
#include <signal.h>

#include <chrono>
#include <exception>
#include <filesystem>

#include <fmt/format.h>

#include "io/atomic_file.h"
#include "pipeline/cache_frames.h"
#include "pipeline/preview_hook.h"

namespace molten {
namespace fs = std::filesystem;

namespace {

using Clock = std::chrono::steady_clock;
double since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }

constexpr const char* kCheckpoint = "checkpoint.bin";

/// Ctrl-C and kill must reach the run's thread (its stop flag, Python's handler), not the writer.
void blockStopSignals() {
  sigset_t set;
  sigemptyset(&set);
  for (int s : {SIGINT, SIGTERM, SIGHUP, SIGQUIT}) sigaddset(&set, s);
  pthread_sigmask(SIG_BLOCK, &set, nullptr);
}

}  // namespace

Status ManifestFile::write() const { return writeFileAtomic(path, json.dump(2) + "\n"); }

bool CheckpointSchedule::due(int frame, bool last) const {
  if (last) return true;
  if (every_ > 0) return frame % every_ == 0;
  return cost_ < 0.0 || since_ * kShare >= cost_;
}

CacheWriter::CacheWriter(std::string directory, std::string format, PreviewSession* preview, ManifestFile& manifest,
                         int checkpointFrame)
    : directory_(std::move(directory)), format_(std::move(format)), preview_(preview), manifest_(manifest),
      framesWritten_(checkpointFrame), checkpointFrame_(checkpointFrame) {
  thread_ = std::thread([this] { work(); });
}

CacheWriter::~CacheWriter() { (void)finish(); }

Status CacheWriter::waitIdle() {
  std::unique_lock lock(mutex_);
  changed_.wait(lock, [&] { return !pending_ && !busy_; });
  if (error_) return *error_;
  return okStatus();
}

void CacheWriter::submit(FrameOutput frame) {
  std::unique_lock lock(mutex_);
  changed_.wait(lock, [&] { return !pending_ && !busy_; });
  if (error_ || stopping_) return;
  pending_ = std::move(frame);
  changed_.notify_all();
}

Status CacheWriter::finish() {
  {
    std::unique_lock lock(mutex_);
    stopping_ = true;
    changed_.notify_all();
  }
  if (thread_.joinable()) thread_.join();
  std::unique_lock lock(mutex_);
  if (error_) return *error_;
  return okStatus();
}

int CacheWriter::framesWritten() const {
  std::unique_lock lock(mutex_);
  return framesWritten_;
}

std::string CacheWriter::checkpointPath() const { return (fs::path(directory_) / kCheckpoint).string(); }

int CacheWriter::checkpointFrame() const {
  std::unique_lock lock(mutex_);
  return checkpointFrame_;
}

CacheWriterTimes CacheWriter::times() const {
  std::unique_lock lock(mutex_);
  return times_;
}

void CacheWriter::work() {
  blockStopSignals();
  for (;;) {
    FrameOutput frame;
    {
      std::unique_lock lock(mutex_);
      changed_.wait(lock, [&] { return pending_ || stopping_; });
      if (!pending_) return;  // stopping, nothing left
      frame = std::move(*pending_);
      pending_.reset();
      busy_ = true;
    }
    Status s = okStatus();
    try {
      s = write(frame);
    } catch (const std::exception& e) {  // allocation, JSON: the run stops like on a write error
      s = Error{fmt::format("frame {}: {}", frame.frame, e.what())};
    }
    if (!s && !frame.checkpoint.empty()) {  // a checkpoint never committed leaves no temporary file
      std::error_code ec;
      fs::remove(frame.checkpoint, ec);
    }
    frame = FrameOutput{};  // its copies are freed before the run's thread makes the next ones
    std::unique_lock lock(mutex_);
    busy_ = false;
    if (!s) error_ = s.error();
    changed_.notify_all();
    if (error_) return;
  }
}

Status CacheWriter::write(FrameOutput& frame) {
  const std::string file = cacheFrameFileName(frame.frame, format_);  // frame_NNNN.ply or .vdb
  auto t = Clock::now();
  if (Status s = writeCacheFrame((fs::path(directory_) / file).string(), frame.particles, format_); !s) return s;
  const double frameSeconds = since(t);
  t = Clock::now();
  if (preview_)
    if (Status s = preview_->addFrame(frame.frame, frame.particles); !s) return s;
  const double previewSeconds = since(t);
  t = Clock::now();
  frame.entry["file"] = file;
  manifest_.json["frames"].push_back(std::move(frame.entry));
  manifest_.json["frames_written"] = frame.frame;
  if (Status s = manifest_.write(); !s) return s;
  const double manifestSeconds = since(t);
  {
    std::unique_lock lock(mutex_);
    framesWritten_ = frame.frame;
    times_.frames += frameSeconds;
    times_.previews += previewSeconds;
    times_.manifests += manifestSeconds;
  }
  if (frame.checkpoint.empty()) return okStatus();
  t = Clock::now();
  if (Status s = commitTemporary(frame.checkpoint, checkpointPath()); !s) return s;
  std::unique_lock lock(mutex_);
  checkpointFrame_ = frame.frame;
  times_.lastCheckpoint = since(t);
  times_.checkpoints += times_.lastCheckpoint;
  ++times_.checkpointCount;
  return okStatus();
}

}  // namespace molten
