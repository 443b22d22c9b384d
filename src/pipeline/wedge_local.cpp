// `molten wedge run`: each variant is a child `molten run` process. Not runScene in threads: the
// thread budget (ThreadLimit, a tbb::global_control) is process-wide, so concurrent runs in one
// process with different limits would all get the smallest; and a child per variant stops on its
// own Ctrl-C after its current frame, like any `molten run`.
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <deque>
#include <filesystem>
#include <fstream>
#include <map>
#include <thread>

#include <fmt/format.h>

#include "io/strict_json.h"
#include "pipeline/subprocess.h"
#include "pipeline/wedge.h"

namespace molten {
namespace fs = std::filesystem;

namespace {

using Clock = std::chrono::steady_clock;
double since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }

std::string duration(double s) {
  if (s < 60) return fmt::format("{:.0f}s", s);
  if (s < 3600) return fmt::format("{}m{:02d}s", int(s) / 60, int(s) % 60);
  return fmt::format("{}h{:02d}m", int(s) / 3600, int(s) / 60 % 60);
}

struct Running {
  const Variant* variant = nullptr;
  Clock::time_point started;
  int framesAtStart = 0;
  std::string log;
  bool signalled = false;
  VariantState state;   ///< as of the last refresh
  double eta = -1.0;    ///< s, < 0 until a frame is written
};

/// The last non-empty line of a child's log: its error message.
std::string lastLine(const std::string& file) {
  std::ifstream in(file);
  std::string line, last;
  while (std::getline(in, line))
    if (line.find_first_not_of(" \r\t") != std::string::npos) last = line;
  const auto cr = last.rfind('\r');
  return cr == std::string::npos ? last : last.substr(cr + 1);
}

void refresh(Running& r) {
  r.state = variantState(*r.variant);
  const int done = r.state.framesWritten - r.framesAtStart;
  if (done > 0 && r.state.framesPlanned > 0)
    r.eta = since(r.started) / done * std::max(0, r.state.framesPlanned - r.state.framesWritten);
}

std::string progressLine(const Running& r) {
  if (r.state.framesPlanned == 0) return fmt::format("  {}  starting  elapsed {}", r.variant->name, duration(since(r.started)));
  return fmt::format("  {}  frame {}/{}  elapsed {}  ETA {}", r.variant->name, r.state.framesWritten,
                     r.state.framesPlanned, duration(since(r.started)), r.eta < 0 ? "?" : duration(r.eta));
}

class Display {
 public:
  explicit Display(bool tty) : tty_(tty) {}
  /// A finished or started variant: a permanent line above the live block.
  void event(const std::string& line) {
    clear();
    std::fprintf(stderr, "%s\n", line.c_str());
  }
  void live(const std::vector<std::string>& lines, bool force) {
    if (tty_) {
      clear();
      for (const std::string& l : lines) std::fprintf(stderr, "%s\033[K\n", l.c_str());
      drawn_ = int(lines.size());
    } else if (since(last_) > 10.0) {  // logs: a snapshot every 10 s
      for (const std::string& l : lines) std::fprintf(stderr, "%s\n", l.c_str());
      last_ = Clock::now();
    } else if (force) {
      std::fprintf(stderr, "%s\n", lines.back().c_str());
    }
    std::fflush(stderr);
  }

 private:
  void clear() {
    if (tty_ && drawn_ > 0) std::fprintf(stderr, "\033[%dA\033[J", drawn_);
    drawn_ = 0;
  }
  bool tty_;
  int drawn_ = 0;
  Clock::time_point last_ = Clock::now();
};

/// The scheduler of one `wedge run`: a queue of variants, the running children, the display.
class LocalRun {
 public:
  LocalRun(const Wedge& w, const LocalRunOptions& o, const fs::path& logs)
      : w_(w), o_(o), logs_(logs), display_(::isatty(STDERR_FILENO)),
        threads_(o.threads.value_or(w.threads)), jobs_(std::max(1, o.jobs)) {}

  LocalRunResult result;

  void enqueue(const Variant& v) {
    const VariantState s = variantState(v);
    if (s.status == "complete" || s.status == "diverged") {  // finished: a rerun would end the same way
      ++(s.status == "complete" ? result.skipped : result.failed);
      display_.event(fmt::format("{}: {} ({} frames), skipped", v.name, s.status, s.framesWritten));
      return;
    }
    queue_.emplace_back(&v, variantStart(s));
  }

  void loop() {
    total_ = queue_.size();
    while (!running_.empty() || (!queue_.empty() && !stopping())) {
      while (!stopping() && !queue_.empty() && int(running_.size()) < jobs_)
        start();
      if (stopping())
        for (auto& [pid, r] : running_)
          if (!r.signalled) r.signalled = ::kill(pid, SIGINT) == 0;  // it stops after its current frame
      int status = 0;
      const pid_t done = ::waitpid(-1, &status, WNOHANG);
      if (done > 0 && running_.count(done)) {
        finish(done, exitCodeOf(status));
        display_.live(snapshot(), true);
        continue;
      }
      display_.live(snapshot(), false);
      std::this_thread::sleep_for(std::chrono::milliseconds(250));
    }
    if (stopping()) result.interrupted += int(queue_.size());
  }

 private:
  bool stopping() const { return o_.stop && o_.stop->load(); }

  void start() {
    auto [v, how] = queue_.front();
    queue_.pop_front();
    Running r;
    r.variant = v;
    r.started = Clock::now();
    r.framesAtStart = variantState(*v).framesWritten;
    r.log = (logs_ / (v->name + ".log")).string();
    auto pid = spawnLogged(variantCommand(w_, *v, o_.molten, threads_, how), r.log);
    if (!pid) {  // counted as failed; the running variants go on
      ++result.failed;
      display_.event(fmt::format("{}: failed to start ({})", v->name, pid.error().message));
      return;
    }
    display_.event(fmt::format("{}: {} ({})", v->name, how == VariantStart::Resume ? "resuming" : "started",
                               fmt::join(v->overrides, " ")));
    running_.emplace(pid.value(), r);
  }

  void finish(pid_t pid, int code) {
    Running& r = running_.at(pid);
    refresh(r);
    const double seconds = since(r.started);
    if (code == 0) {
      ++result.complete;
      durations_.push_back(seconds);
      display_.event(fmt::format("{}: complete ({} frames in {})", r.variant->name, r.state.framesWritten,
                                 duration(seconds)));
    } else if (code == 130) {
      ++result.interrupted;
      display_.event(fmt::format("{}: interrupted after frame {}; `molten wedge run` again resumes it",
                                 r.variant->name, r.state.framesWritten));
    } else {
      ++result.failed;
      display_.event(fmt::format("{}: failed (exit {}): {} (log: {})", r.variant->name, code, lastLine(r.log), r.log));
    }
    running_.erase(pid);
  }

  /// A line per running variant, then the wedge's: the remaining frames of the running variants
  /// at their own pace plus the queued ones at the mean variant time, over the jobs.
  std::vector<std::string> snapshot() {
    std::vector<std::string> lines;
    double remaining = 0.0, estimate = 0.0;
    int estimated = 0;
    for (auto& [pid, r] : running_) {
      refresh(r);
      lines.push_back(progressLine(r));
      if (r.eta < 0) continue;
      remaining += r.eta;
      estimate += since(r.started) + r.eta;
      ++estimated;
    }
    double mean = 0.0;
    for (double d : durations_) mean += d / double(durations_.size());
    if (durations_.empty() && estimated > 0) mean = estimate / estimated;
    const double eta = (remaining + mean * double(queue_.size())) / double(jobs_);
    const bool known = (mean > 0 || queue_.empty()) && estimated == int(running_.size());
    lines.push_back(fmt::format("wedge {}: {} of {} done, {} running, {} queued, elapsed {}, ETA {}", w_.name,
                                total_ - queue_.size() - running_.size(), total_, running_.size(), queue_.size(),
                                duration(since(began_)), known ? duration(eta) : "?"));
    return lines;
  }

  const Wedge& w_;
  const LocalRunOptions& o_;
  fs::path logs_;
  Display display_;
  int threads_, jobs_;
  std::deque<std::pair<const Variant*, VariantStart>> queue_;
  std::size_t total_ = 0;
  std::map<pid_t, Running> running_;
  std::vector<double> durations_;
  Clock::time_point began_ = Clock::now();
};

}  // namespace

Result<LocalRunResult> runWedgeLocally(const Wedge& w, const std::vector<Variant>& variants,
                                       const LocalRunOptions& options) {
  const auto started = Clock::now();
  const fs::path logs = fs::path(w.directory) / "logs";
  std::error_code ec;
  fs::create_directories(logs, ec);
  if (ec) return Error{fmt::format("{}: cannot create the wedge directory ({})", logs.string(), ec.message())};
  LocalRun run(w, options, logs);
  for (const Variant& v : variants) run.enqueue(v);
  run.loop();
  run.result.wallSeconds = since(started);
  return run.result;
}

}  // namespace molten
