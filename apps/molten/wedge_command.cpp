#include "wedge_command.h"

#include <unistd.h>

#include <atomic>
#include <csignal>
#include <filesystem>
#include <memory>
#include <sstream>
#include <string>

#include <fmt/format.h>

#include "pipeline/wedge.h"

namespace molten_cli {
namespace {

std::atomic<bool> gWedgeStop{false};
extern "C" void onWedgeSignal(int) { gWedgeStop.store(true); }

int failLines(const std::string& message) {
  std::istringstream lines(message);
  for (std::string line; std::getline(lines, line);) fmt::print(stderr, "molten: error: {}\n", line);
  return 1;
}

/// The running binary, so variants run with the same molten (a relative argv[0] would break under --chdir).
std::string selfPath() {
  std::error_code ec;
  const auto p = std::filesystem::read_symlink("/proc/self/exe", ec);
  return ec ? std::string("molten") : p.string();
}

}  // namespace

struct WedgeCommand {
  CLI::App* wedge = nullptr;
  CLI::App *validate = nullptr, *plan = nullptr, *run = nullptr, *submit = nullptr, *status = nullptr,
           *collect = nullptr;
  std::string file;
  int jobs = 1, threads = 0, cpus = 0;
  std::string partition, time;
};

WedgeCommand* addWedgeCommand(CLI::App& app) {
  static WedgeCommand c;
  c.wedge = app.add_subcommand("wedge", "wedges and ensembles: many variants of one scene (docs/wedges.md)");
  c.wedge->require_subcommand(1);
  c.validate = c.wedge->add_subcommand("validate", "check the wedge file and every variant as `molten run` would");
  c.plan = c.wedge->add_subcommand("plan", "list the variants: overrides, cache directories, states");
  c.run = c.wedge->add_subcommand("run", "run the unfinished variants here (finished ones are skipped, interrupted ones resumed)");
  c.submit = c.wedge->add_subcommand("submit", "submit the unfinished variants as one Slurm array job (sbatch --array)");
  c.status = c.wedge->add_subcommand("status", "the Slurm job's tasks (squeue, sacct) and each variant's cache");
  c.collect = c.wedge->add_subcommand("collect", "write summary.csv and, on a heightfield, the inundation probability");
  for (CLI::App* s : {c.validate, c.plan, c.run, c.submit, c.status, c.collect})
    s->add_option("wedge", c.file, "wedge file (JSON)")->required();
  c.run->add_option("-j,--jobs", c.jobs, "variants at once (default 1)")->check(CLI::PositiveNumber);
  c.run->add_option("--threads", c.threads, "worker threads per variant (default: the wedge's threads)")
      ->check(CLI::PositiveNumber);
  c.submit->add_option("--partition", c.partition, "Slurm partition (default: the wedge's slurm.partition, else the cluster's)");
  c.submit->add_option("--cpus-per-task", c.cpus, "CPUs and threads per variant (default: the wedge's slurm.cpus_per_task)")
      ->check(CLI::PositiveNumber);
  c.submit->add_option("--time", c.time, "time limit per variant, sbatch syntax (default: the wedge's slurm.time)");
  return &c;
}

bool wedgeParsed(const WedgeCommand* c) { return c->wedge->parsed(); }

int runWedgeCommand(const WedgeCommand* c) {
  auto wedge = molten::loadWedge(c->file);
  if (!wedge) return failLines(wedge.error().message);
  const std::vector<molten::Variant> variants = molten::wedgeVariants(wedge.value());
  const bool checks = !(c->status->parsed() || c->collect->parsed());
  if (checks)
    if (molten::Status s = molten::validateWedge(wedge.value(), variants); !s) return failLines(s.error().message);
  if (c->validate->parsed()) {
    fmt::print("{}: valid ({} variants of {})\n", c->file, variants.size(), wedge->scene);
    return 0;
  }
  if (c->plan->parsed()) {
    fmt::print("{}", molten::describePlan(wedge.value(), variants));
    return 0;
  }
  if (c->run->parsed()) {
    std::signal(SIGINT, onWedgeSignal);
    std::signal(SIGTERM, onWedgeSignal);
    molten::LocalRunOptions options{selfPath(), c->jobs, std::nullopt, &gWedgeStop};
    if (c->threads > 0) options.threads = c->threads;
    auto done = molten::runWedgeLocally(wedge.value(), variants, options);
    if (!done) return failLines(done.error().message);
    fmt::print("wedge {}: {} complete, {} skipped (complete before), {} failed, {} interrupted in {:.1f} s\n",
               wedge->name, done->complete, done->skipped, done->failed, done->interrupted, done->wallSeconds);
    return done->failed > 0 ? 1 : done->interrupted > 0 ? 130 : 0;
  }
  if (c->submit->parsed()) {
    molten::SlurmSubmitOptions options{selfPath(), std::nullopt, std::nullopt, std::nullopt};
    if (!c->partition.empty()) options.partition = c->partition;
    if (!c->time.empty()) options.time = c->time;
    if (c->cpus > 0) options.cpusPerTask = c->cpus;
    auto job = molten::submitWedge(wedge.value(), variants, options);
    if (!job) return failLines(job.error().message);
    if (job->empty()) fmt::print("wedge {}: every variant is finished; nothing to submit\n", wedge->name);
    else fmt::print("wedge {}: submitted Slurm job {}\n", wedge->name, job.value());
    return 0;
  }
  if (c->status->parsed()) {
    auto text = molten::wedgeStatus(wedge.value(), variants);
    if (!text) return failLines(text.error().message);
    fmt::print("{}", text.value());
    return 0;
  }
  auto collected = molten::collectWedge(wedge.value(), variants);
  if (!collected) return failLines(collected.error().message);
  fmt::print("wedge {}: {} of {} variants complete -> {}\n", wedge->name, collected->complete, collected->variants,
             collected->summary);
  if (!collected->raster.empty())
    fmt::print("inundation probability (max {:.3g}) -> {}, {}\n", collected->maxProbability, collected->raster,
               collected->image);
  if (collected->complete < collected->variants)
    fmt::print(stderr, "molten: warning: {} variants are not complete; the summary lists their state and the hazard "
                       "map counts only complete ones\n", collected->variants - collected->complete);
  return 0;
}

}  // namespace molten_cli
