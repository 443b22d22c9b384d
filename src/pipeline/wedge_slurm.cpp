// `molten wedge submit` and `status`: one `sbatch --array` job per submission, each task exec'ing
// the argv of its variant from a NUL-separated file, so no scene value passes through a shell.
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <map>
#include <sstream>

#include <fmt/format.h>
#include <fmt/ranges.h>

#include "io/atomic_file.h"
#include "io/strict_json.h"
#include "pipeline/subprocess.h"
#include "pipeline/wedge.h"

namespace molten {
namespace fs = std::filesystem;

namespace {

std::string shellQuoted(const std::string& s) {
  std::string out = "'";
  for (char c : s) out += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return out + "'";
}

std::string firstLine(const std::string& text) {
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);)
    if (line.find_first_not_of(" \t\r") != std::string::npos) return line;
  return "";
}

fs::path slurmDirectory(const Wedge& w) { return fs::path(w.directory) / "slurm"; }

/// The job of the last submission, from DIRECTORY/slurm/job.json ("" when none).
std::string submittedJob(const Wedge& w) {
  try {
    return readJsonFile((slurmDirectory(w) / "job.json").string()).value("job_id", std::string());
  } catch (const std::exception&) {
    return "";
  }
}

bool finished(const std::string& state) {
  for (const char* s : {"COMPLETED", "FAILED", "CANCELLED", "TIMEOUT", "OUT_OF_MEMORY", "NODE_FAIL", "PREEMPTED",
                        "BOOT_FAIL", "DEADLINE"})
    if (state == s) return true;
  return false;
}

std::size_t active(const std::map<int, std::string>& states) {
  std::size_t n = 0;
  for (const auto& [task, state] : states) n += !finished(state);
  return n;
}

/// Array task id -> state, from squeue (which keeps finished tasks for the cluster's MinJobAge).
std::map<int, std::string> queuedTasks(const std::string& job, std::string& note) {
  std::map<int, std::string> states;
  auto q = runProcess({"squeue", "-h", "-r", "-t", "all", "-j", job, "-o", "%K %T"});
  if (!q) {
    note += fmt::format("squeue: {}\n", q.error().message);
    return states;
  }
  std::istringstream in(q->out);
  int task = 0;
  std::string state;
  while (in >> task >> state) states[task] = state;
  return states;
}

/// Array task id -> "STATE (exit X:Y)", from sacct; needs Slurm's accounting, which a cluster may lack.
std::map<int, std::string> accountedTasks(const std::string& job, std::string& note) {
  std::map<int, std::string> states;
  auto a = runProcess({"sacct", "-n", "-P", "-X", "-j", job, "--format=JobID,State,ExitCode"});
  if (!a || a->exitCode != 0) {
    note += fmt::format("sacct: {}\n", a ? firstLine(a->err) : a.error().message);
    return states;
  }
  std::istringstream in(a->out);
  for (std::string line; std::getline(in, line);) {
    const auto bar = line.find('|'), bar2 = line.rfind('|'), under = line.find('_');
    if (bar == std::string::npos || under == std::string::npos || under > bar) continue;
    const std::string task = line.substr(under + 1, bar - under - 1);
    if (task.empty() || task.size() > 9 || task.find_first_not_of("0123456789") != std::string::npos) continue;
    states[std::stoi(task)] = fmt::format("{} (exit {})", line.substr(bar + 1, bar2 - bar - 1), line.substr(bar2 + 1));
  }
  return states;
}

Status writeTasks(const Wedge& w, const std::vector<const Variant*>& todo, const SlurmSubmitOptions& o, int cpus) {
  const fs::path dir = slurmDirectory(w), tasks = dir / "tasks";
  std::error_code ec;
  fs::create_directories(tasks, ec);
  if (ec) return Error{fmt::format("{}: cannot create the job directory ({})", tasks.string(), ec.message())};
  for (const Variant* v : todo) {
    std::string argv;  // NUL-separated: bash's `mapfile -d ''` reads it back word for word
    for (const std::string& a : variantCommand(w, *v, o.molten, cpus, variantStart(variantState(*v))))
      argv += a + '\0';
    if (Status s = writeFileAtomic((tasks / fmt::format("{}.argv", v->index)).string(), argv); !s) return s;
  }
  const std::string script = fmt::format(
      "#!/bin/bash\n"
      "# molten wedge {}: array task N runs variant N (tasks/N.argv, written by `molten wedge submit`)\n"
      "set -euo pipefail\n"
      "mapfile -d '' -t argv < {}/\"$SLURM_ARRAY_TASK_ID.argv\"\n"
      "exec \"${{argv[@]}}\"\n",
      w.name, shellQuoted(fs::absolute(tasks).string()));
  return writeFileAtomic((dir / "job.sh").string(), script);
}

}  // namespace

Result<std::string> submitWedge(const Wedge& w, const std::vector<Variant>& variants, const SlurmSubmitOptions& o) {
  if (!onPath("sbatch"))
    return Error{"sbatch: not found on PATH: Slurm is not installed here (Debian: slurm-client); nothing was submitted"};
  if (const std::string job = submittedJob(w); !job.empty()) {
    std::string note;
    if (active(queuedTasks(job, note)) > 0)
      return Error{fmt::format("{}: Slurm job {} of this wedge is still queued or running; wait for it (molten wedge "
                               "status) or scancel it; nothing was submitted", w.file, job)};
  }
  std::vector<const Variant*> todo;
  std::vector<int> indices;
  for (const Variant& v : variants) {
    const VariantState s = variantState(v);
    if (s.status == "complete" || s.status == "diverged") continue;
    todo.push_back(&v);
    indices.push_back(v.index);
  }
  if (todo.empty()) return std::string();
  const int cpus = o.cpusPerTask.value_or(w.slurm.cpusPerTask);
  const std::string partition = o.partition.value_or(w.slurm.partition), time = o.time.value_or(w.slurm.time);
  const fs::path dir = slurmDirectory(w);
  std::error_code ec;
  fs::path created;  // the outermost folder this submission creates, removed again on failure
  for (fs::path p = fs::absolute(w.directory).lexically_normal(); !p.empty() && !fs::exists(p, ec); p = p.parent_path())
    created = p;
  fs::remove_all(dir, ec);  // the last submission's files: its job is no longer queued
  auto discard = [&](Error e) {
    fs::remove_all(created.empty() ? dir : created, ec);
    return e;
  };
  if (Status s = writeTasks(w, todo, o, cpus); !s) return discard(s.error());
  std::vector<std::string> argv = {"sbatch", "--parsable", "--job-name=molten-" + w.name,
                                   fmt::format("--array={}", fmt::join(indices, ",")),
                                   fmt::format("--cpus-per-task={}", cpus), "--time=" + time,
                                   "--chdir=" + fs::current_path().string(),
                                   "--output=" + fs::absolute(dir / "task_%a.log").string()};
  if (!partition.empty()) argv.push_back("--partition=" + partition);
  argv.push_back(fs::absolute(dir / "job.sh").string());
  auto sbatch = runProcess(argv);
  if (!sbatch) return discard(Error{fmt::format("{}; nothing was submitted", sbatch.error().message)});
  const std::string out = firstLine(sbatch->out);
  const std::string job = out.substr(0, out.find(';'));
  if (sbatch->exitCode != 0 || job.empty() || job.find_first_not_of("0123456789") != std::string::npos) {
    std::string why = firstLine(sbatch->err);
    if (why.empty()) why = fmt::format("exit {}, no message", sbatch->exitCode);
    return discard(Error{fmt::format("sbatch refused the job ({}); nothing was submitted", why)});
  }
  nlohmann::json record = {{"job_id", job}, {"wedge", w.file}, {"array", indices}, {"cpus_per_task", cpus},
                           {"time", time}, {"partition", partition}, {"command", argv}};
  if (Status s = writeFileAtomic((dir / "job.json").string(), record.dump(2) + "\n"); !s)
    return Error{fmt::format("Slurm job {} was submitted, but {}", job, s.error().message)};
  return job;
}

Result<std::string> wedgeStatus(const Wedge& w, const std::vector<Variant>& variants) {
  const std::string job = submittedJob(w);
  std::string note;
  std::map<int, std::string> queued, accounted;
  if (!job.empty()) {
    queued = queuedTasks(job, note);
    accounted = accountedTasks(job, note);
  }
  std::string out = job.empty() ? fmt::format("wedge {}: no Slurm job submitted; the caches say:\n", w.name)
                                : fmt::format("wedge {}: Slurm job {}\n", w.name, job);
  std::map<std::string, int> counts;
  for (const Variant& v : variants) {
    const VariantState s = variantState(v);
    std::string slurm = queued.count(v.index) ? queued[v.index] : accounted.count(v.index) ? accounted[v.index] : "-";
    ++counts[s.status];
    out += fmt::format("  {}  slurm {}  cache {} {}/{}\n", v.name, slurm, s.status, s.framesWritten, s.framesPlanned);
  }
  std::string totals;
  for (const auto& [status, n] : counts) totals += fmt::format("{}{} {}", totals.empty() ? "" : ", ", n, status);
  out += fmt::format("{} variants: {}; {} Slurm tasks queued or running\n", variants.size(), totals, active(queued));
  std::istringstream notes(note);
  for (std::string line; std::getline(notes, line);) out += "  note: " + line + "\n";
  return out;
}

}  // namespace molten
