#include "pipeline/frame_jobs.h"

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <mutex>
#include <map>
#include <optional>
#include <string>
#include <system_error>

#include <fmt/format.h>

#include "core/parallel.h"
#include "io/atomic_file.h"
#include "io/strict_json.h"

namespace molten {
namespace fs = std::filesystem;
namespace {

using Clock = std::chrono::steady_clock;

/// Frame -> the modification time of its first output when this job wrote it (file clock ticks).
using Stamped = std::map<int, long long>;

long long ticks(fs::file_time_type t) { return static_cast<long long>(t.time_since_epoch().count()); }

/// Frames the stamp records for exactly these settings (none for other settings or no stamp).
Stamped stampedFrames(const FrameJob& job) {
  Stamped frames;
  if (!fs::exists(job.stampFile)) return frames;
  try {
    const nlohmann::json stamp = readJsonFile(job.stampFile);
    if (stamp.value("settings", nlohmann::json()) != job.settings) return frames;
    const nlohmann::json list = stamp.value("frames", nlohmann::json::object());
    for (const auto& [frame, made] : list.items()) frames[std::stoi(frame)] = made.get<long long>();
  } catch (const std::exception&) {
    frames.clear();  // an unreadable stamp vouches for nothing: redo
  }
  return frames;
}

/// The outputs are the ones this job wrote (a run writing the same preview PNGs changes their
/// time), all present, and none older than the input.
bool upToDate(const FrameJob& job, int f, long long made) {
  std::error_code ec;
  const auto input = fs::last_write_time(job.input(f), ec);
  if (ec) return false;
  const std::vector<std::string> outputs = job.outputs(f);
  for (std::size_t k = 0; k < outputs.size(); ++k) {
    const auto t = fs::last_write_time(outputs[k], ec);
    if (ec || t < input || (k == 0 && ticks(t) != made)) return false;
  }
  return true;
}

std::optional<long long> madeAt(const FrameJob& job, int f) {
  std::error_code ec;
  const auto outputs = job.outputs(f);
  if (outputs.empty()) return std::nullopt;
  const auto t = fs::last_write_time(outputs.front(), ec);
  if (ec) return std::nullopt;
  return ticks(t);
}

Status writeStamp(const FrameJob& job, const Stamped& frames) {
  nlohmann::json list = nlohmann::json::object();
  for (const auto& [frame, made] : frames) list[std::to_string(frame)] = made;
  const nlohmann::json stamp = {{"settings", job.settings}, {"frames", list}};
  return writeFileAtomic(job.stampFile, stamp.dump(1) + "\n");
}

}  // namespace

Result<FrameJobSummary> runFrameJob(const FrameJob& job) {
  const auto started = Clock::now();
  Stamped stamped = stampedFrames(job);
  const int total = job.last - job.first + 1;
  std::vector<Status> status(std::size_t(total), okStatus());
  std::vector<char> skipped(std::size_t(total), 0), finished(std::size_t(total), 0);
  std::mutex report;
  FrameJobProgress p;
  p.total = total;
  // One frame per task: frames are independent, and each one's own pixels or voxels go through
  // parallelFor again inside it.
  parallelFor(0, std::size_t(total), [&](std::size_t k) {
    const int f = job.first + int(k);
    const auto entry = stamped.find(f);
    const bool skip = !job.force && entry != stamped.end() && upToDate(job, f, entry->second);
    if (!skip) status[k] = job.make(f);
    const std::lock_guard<std::mutex> lock(report);
    skipped[k] = skip;
    finished[k] = status[k].ok();
    p.frame = f;
    ++p.done;
    p.skipped += skip;
    p.elapsedSeconds = std::chrono::duration<double>(Clock::now() - started).count();
    p.etaSeconds = p.elapsedSeconds / p.done * (total - p.done);
    if (job.progress) job.progress(p);
  }, 1);
  FrameJobSummary summary;
  for (int k = 0; k < total; ++k) {
    const int f = job.first + k;
    stamped.erase(f);
    if (!finished[std::size_t(k)]) continue;
    if (auto made = madeAt(job, f)) stamped[f] = *made;
    (skipped[std::size_t(k)] ? summary.skipped : summary.made) += 1;
  }
  // Frames of this job outside the span keep their record; frames made under other settings do not.
  if (Status s = writeStamp(job, stamped); !s) return s.error();
  for (const Status& s : status)
    if (!s) return s.error();
  summary.wallSeconds = std::chrono::duration<double>(Clock::now() - started).count();
  return summary;
}

}  // namespace molten
