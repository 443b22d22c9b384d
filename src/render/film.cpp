#include "render/film.h"

#include <fcntl.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <sstream>
#include <vector>

#include <fmt/format.h>

extern char** environ;

namespace molten {
namespace {

/// ffmpeg reads a leading '-' as an option and '%' in an image pattern as a format.
std::string plainPath(const std::string& path) { return path.starts_with('-') ? "./" + path : path; }
std::string escapePercent(const std::string& s) {
  std::string out;
  for (char c : s) out += c == '%' ? std::string("%%") : std::string(1, c);
  return out;
}

std::vector<std::string> ffmpegArguments(const FilmSettings& s, const std::string& tmp) {
  return {s.program, "-nostdin", "-hide_banner", "-loglevel", "warning", "-y",
          "-framerate", fmt::format("{}", s.fps), "-start_number", std::to_string(s.firstFrame),
          "-i", plainPath(escapePercent(s.frameDirectory) + "/frame_%04d.png"),
          "-frames:v", std::to_string(s.frameCount), "-c:v", "libx264", "-preset", "medium", "-crf", "20",
          "-pix_fmt", "yuv420p", "-movflags", "+faststart", "-f", "mp4", plainPath(tmp)};
}

/// Last non-empty line of the log, for a one-line error.
std::string lastLine(const std::string& file) {
  std::ifstream in(file);
  std::string line, last;
  while (std::getline(in, line))
    if (!line.empty()) last = line;
  return last.empty() ? "no message" : last;
}

/// Runs argv (no shell) with stdin from /dev/null and stdout + stderr into the log; the exit code.
Result<int> runLogged(const std::vector<std::string>& args, const std::string& logFile) {
  std::vector<char*> argv;
  for (const std::string& a : args) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, 0, "/dev/null", O_RDONLY, 0);
  posix_spawn_file_actions_addopen(&actions, 2, logFile.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawn_file_actions_adddup2(&actions, 2, 1);
  pid_t pid = 0;
  const int spawned = posix_spawnp(&pid, argv[0], &actions, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  // A failing file action (say, an unwritable log) also comes back here, hence the PATH check.
  if (spawned == ENOENT && !programOnPath(args[0])) return encoderMissing(args[0]);
  if (spawned != 0)
    return Error{fmt::format("cannot start {} with its log at {} ({})", args[0], logFile, std::strerror(spawned))};
  int status = 0;
  while (::waitpid(pid, &status, 0) < 0)
    if (errno != EINTR) return Error{fmt::format("waiting for {} failed ({})", args[0], std::strerror(errno))};
  if (WIFSIGNALED(status)) return 128 + WTERMSIG(status);
  return WEXITSTATUS(status);
}

Status checkSettings(const FilmSettings& s) {
  if (s.frameCount < 1) return Error{fmt::format("{}: no frames to encode", s.output)};
  if (!(s.fps > 0.0)) return Error{fmt::format("{}: fps must be > 0 (got {})", s.output, s.fps)};
  if (s.width % 2 != 0 || s.height % 2 != 0)
    return Error{fmt::format("{}: H.264 (yuv420p) needs even image sizes, got {}x{}", s.output, s.width, s.height)};
  return okStatus();
}

}  // namespace

std::string previewFrameName(int frame) { return fmt::format("frame_{:04d}.png", frame); }

Error encoderMissing(const std::string& program) {
  if (program == "ffmpeg") return Error{"ffmpeg not found: install it with apt-get install ffmpeg"};
  return Error{fmt::format("{} not found (the film encoder; ffmpeg: install it with apt-get install ffmpeg)", program)};
}

bool programOnPath(const std::string& program) {
  if (program.find('/') != std::string::npos) return ::access(program.c_str(), X_OK) == 0;
  const char* path = std::getenv("PATH");
  std::istringstream dirs(path ? path : "/usr/bin:/bin");
  std::string dir;
  while (std::getline(dirs, dir, ':'))
    if (::access(((dir.empty() ? "." : dir) + "/" + program).c_str(), X_OK) == 0) return true;
  return false;
}

Result<std::string> encodeFilm(const FilmSettings& s) {
  if (Status ok = checkSettings(s); !ok) return ok.error();
  if (!programOnPath(s.program)) return encoderMissing(s.program);
  const std::string tmp = fmt::format("{}.tmp{}", s.output, ::getpid());
  auto code = runLogged(ffmpegArguments(s, tmp), s.logFile);
  if (!code) return code.error();
  if (code.value() != 0) {
    std::remove(tmp.c_str());
    return Error{fmt::format("{}: {} failed (exit {}): {} (log: {})", s.output, s.program, code.value(),
                             lastLine(s.logFile), s.logFile)};
  }
  if (std::rename(tmp.c_str(), s.output.c_str()) != 0) {
    const int err = errno;
    std::remove(tmp.c_str());
    return Error{fmt::format("{}: cannot finish the film ({})", s.output, std::strerror(err))};
  }
  return s.output;
}

}  // namespace molten
