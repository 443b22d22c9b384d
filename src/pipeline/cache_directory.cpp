#include "pipeline/cache_directory.h"

#include <fcntl.h>
#include <signal.h>
#include <sys/file.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <filesystem>
#include <regex>
#include <system_error>

#include <fmt/format.h>

namespace molten {
namespace fs = std::filesystem;

namespace {

/// Files in dir whose names match the pattern (none if dir is not a directory).
void matching(const fs::path& dir, const std::regex& pattern, std::vector<std::string>& out) {
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) return;
  for (fs::directory_iterator it(dir, ec), end; !ec && it != end; it.increment(ec))
    if (it->is_regular_file(ec) && std::regex_match(it->path().filename().string(), pattern))
      out.push_back(it->path().string());
}

}  // namespace

Result<CacheLock> CacheLock::acquire(const std::string& directory) {
  const int fd = ::open(directory.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (fd < 0) return CacheLock(-1);  // prepareDirectory reports an unusable directory
  if (::flock(fd, LOCK_EX | LOCK_NB) == 0) return CacheLock(fd);
  const int err = errno;
  ::close(fd);
  if (err == EWOULDBLOCK)
    return Error{fmt::format("{}: another molten run is writing this cache; wait for it to finish, or choose another "
                             "directory", directory)};
  return CacheLock(-1);
}

CacheLock& CacheLock::operator=(CacheLock&& other) noexcept {
  if (this != &other) {
    if (fd_ >= 0) ::close(fd_);
    fd_ = other.fd_;
    other.fd_ = -1;
  }
  return *this;
}

CacheLock::~CacheLock() {
  if (fd_ >= 0) ::close(fd_);  // closing the descriptor lets go of the flock
}

std::vector<std::string> cacheFiles(const std::string& directory) {
  const fs::path dir(directory);
  std::vector<std::string> out;
  matching(dir, std::regex(R"(manifest\.json|checkpoint\.bin|frame_\d+\.(ply|vdb)|preview\.mp4)"), out);
  matching(dir / "preview", std::regex(R"(frame_\d+\.png|framing\.json|render_job\.json)"), out);
  matching(dir / "mesh", std::regex(R"(surface_\d+\.(ply|vdb)|mesh_job\.json)"), out);
  std::sort(out.begin(), out.end());
  return out;
}

void removeCacheFiles(const std::vector<std::string>& files, const std::vector<std::string>& keep) {
  std::error_code ec;
  for (const std::string& f : files)
    if (std::find(keep.begin(), keep.end(), f) == keep.end()) fs::remove(f, ec);
}

void removeStaleTemporaries(const std::string& directory) {
  const std::regex temporary(R"(.+\.tmp(\d+))");
  for (const fs::path dir : {fs::path(directory), fs::path(directory) / "preview", fs::path(directory) / "mesh"}) {
    std::vector<std::string> found;
    matching(dir, temporary, found);
    for (const std::string& f : found) {
      std::smatch m;
      const std::string name = fs::path(f).filename().string();
      if (!std::regex_match(name, m, temporary)) continue;
      const long pid = std::stol(m[1].str().substr(0, 9));
      const bool running = ::kill(pid_t(pid), 0) == 0 || errno == EPERM;
      std::error_code ec;
      if (!running) fs::remove(f, ec);
    }
  }
}

}  // namespace molten
