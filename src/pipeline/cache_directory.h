#pragma once
// One cache per directory: what a run's directory holds of an earlier cache (its frames,
// checkpoint and manifest, and what `render`, `mesh` and the run's preview derived from them),
// so that a new run refuses to mix with it or, with --overwrite, replaces it whole.
#include <string>
#include <vector>

#include "core/result.h"

namespace molten {

/// A run's exclusive hold on its cache directory (flock on the directory itself: no file is
/// added, and the hold ends with the process however it ends). Two runs writing one directory
/// would interleave their frames into a cache of neither. Where the filesystem has no locks
/// (some network mounts) the run goes on unlocked.
class CacheLock {
 public:
  static Result<CacheLock> acquire(const std::string& directory);
  CacheLock(CacheLock&& other) noexcept : fd_(other.fd_) { other.fd_ = -1; }
  CacheLock& operator=(CacheLock&& other) noexcept;
  CacheLock(const CacheLock&) = delete;
  CacheLock& operator=(const CacheLock&) = delete;
  ~CacheLock();

 private:
  explicit CacheLock(int fd) : fd_(fd) {}
  int fd_ = -1;
};

/// The files of a cache in `directory`: manifest.json, checkpoint.bin, frame_NNNN.ply|vdb,
/// preview.mp4, preview/frame_NNNN.png, framing.json and render_job.json, mesh/surface_NNNN.ply|vdb
/// and mesh_job.json. Empty when there is none.
std::vector<std::string> cacheFiles(const std::string& directory);
/// Removes the files of an earlier cache except those the new run has written (`keep`, by name).
void removeCacheFiles(const std::vector<std::string>& files, const std::vector<std::string>& keep);
/// Removes NAME.tmpPID files left in the directory (and its preview/, mesh/) by writers that
/// were killed: PID names no running process.
void removeStaleTemporaries(const std::string& directory);

}  // namespace molten
