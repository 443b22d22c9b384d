// The molten command line: argument parsing plus library calls.
#include <unistd.h>

#include <atomic>
#include <csignal>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>
#include <fmt/format.h>

#include "pipeline/mesh_cache.h"
#include "pipeline/probe.h"
#include "pipeline/render_cache.h"
#include "pipeline/run.h"
#include "scene/scene.h"
#include "wedge_command.h"

namespace {

std::atomic<bool> gStop{false};
extern "C" void onSignal(int) { gStop.store(true); }

std::string duration(double s) {
  if (s < 60) return fmt::format("{:.0f}s", s);
  return fmt::format("{}m{:02d}s", int(s) / 60, int(s) % 60);
}

// CLI11's PositiveNumber and NonNegativeNumber print DBL_MAX in full in their messages.
CLI::Validator atLeast(double lo, bool open) {
  return CLI::Validator(
      [lo, open](std::string& v) -> std::string {
        char* end = nullptr;
        const double x = std::strtod(v.c_str(), &end);
        const bool ok = end != v.c_str() && *end == '\0' && std::isfinite(x) && (open ? x > lo : x >= lo);
        return ok ? std::string() : fmt::format("must be a number {} {} (got {})", open ? ">" : ">=", lo, v);
      },
      open ? fmt::format("> {}", lo) : fmt::format(">= {}", lo));
}
const CLI::Validator kPositive = atLeast(0.0, true), kNonNegative = atLeast(0.0, false);

/// --checkpoint-every: "auto" (or 0, as in the scene key) or a whole number of frames.
int checkpointInterval(const std::string& v) { return v == "auto" ? 0 : std::stoi(v); }
const CLI::Validator kCheckpointInterval(
    [](std::string& v) -> std::string {
      const bool digits = !v.empty() && v.size() <= 9 && v.find_first_not_of("0123456789") == std::string::npos;
      return v == "auto" || digits
                 ? std::string()
                 : fmt::format("must be auto or a whole number of frames (got {})", v);
    },
    "auto or N");

int fail(const std::string& message) {
  fmt::print(stderr, "molten: error: {}\n", message);
  return 1;
}

/// Per-frame progress of `molten render` and `molten mesh`, like run's: a line rewritten in place
/// on a terminal, one line per twentieth of the job otherwise.
molten::FrameJobSink frameProgress(const char* verb) {
  const bool tty = ::isatty(STDERR_FILENO);
  return [tty, verb](const molten::FrameJobProgress& p) {
    const int every = std::max(1, p.total / 20);
    if (!tty && p.done % every != 0 && p.done != p.total) return;
    fmt::print(stderr, "{}{} frame {:>4}  {:>4}/{} done{}  elapsed {}  ETA {}{}", tty ? "\r" : "", verb, p.frame,
               p.done, p.total, p.skipped > 0 ? fmt::format(" ({} already)", p.skipped) : std::string(),
               duration(p.elapsedSeconds), duration(p.etaSeconds), tty ? "   " : "\n");
    if (tty && p.done == p.total) fmt::print(stderr, "\n");
  };
}

std::string skippedNote(int skipped) {
  return skipped > 0 ? fmt::format("; {} already done, kept (--force redoes them)", skipped) : std::string();
}

int runCommand(const std::string& file, const std::vector<std::string>& sets,
               molten::RunOptions options) {
  auto scene = molten::loadScene(file, sets);
  if (!scene) return fail(scene.error().message);
  options.warning = [](const std::string& w) { fmt::print(stderr, "molten: warning: {}\n", w); };
  std::signal(SIGINT, onSignal);
  std::signal(SIGTERM, onSignal);
  options.stop = &gStop;
  const bool tty = ::isatty(STDERR_FILENO);
  const int frames = options.frames.value_or(scene->time.frames);
  const int every = std::max(1, frames / 20);
  auto progress = [&](const molten::RunProgress& p) {
    if (!tty && p.frame % every != 0 && p.frame != p.frames) return;
    const std::string solver =  // SPH: sub-steps, iterations per sub-step, worst compression
        p.subSteps == 0 ? std::string()
                        : fmt::format("  {} sub-steps  {:.0f} pressure + {:.0f} viscosity its  density err {:.2f} %",
                                      p.subSteps, p.pressureIterations, p.viscosityIterations,
                                      100.0 * p.maxDensityError);
    const std::string flow =  // front, with a thermal section the frozen share, and emitters that fall behind
        fmt::format("  front {:.3g} m{}{}", p.front,
                    p.thermal ? fmt::format("  solid {:.1f} %", 100.0 * p.solidFraction) : std::string(),
                    p.shortfall.empty() ? std::string()
                                        : fmt::format("  WARNING {} (emitted {:.4g} of {:.4g} m^3)", p.shortfall,
                                                      p.emittedVolume, p.requestedVolume));
    fmt::print(stderr, "{}frame {:>4}/{}  particles {:>8}  {:>7.1f} steps/s  {:>6.1f} neighbours{}{}  elapsed {}  ETA {}{}",
               tty ? "\r" : "", p.frame, p.frames, p.particles, p.stepsPerSecond, p.meanNeighbors, solver, flow,
               duration(p.elapsedSeconds), duration(p.etaSeconds), tty ? "   " : "\n");
  };
  auto result = molten::runScene(scene.value(), options, progress);
  if (tty) fmt::print(stderr, "\n");
  if (!result) return fail(result.error().message);
  const molten::RunSummary& s = result.value();
  fmt::print("{}: {} frames, {} steps, {} particles in {:.2f} s -> {}\n", s.status, s.framesWritten,
             s.steps, s.particles, s.wallSeconds, s.directory);
  if (!s.film.empty()) fmt::print("film: {}\n", s.film);
  if (s.status != "complete") {
    fmt::print(stderr, "molten: {}\n", s.message);
    return s.status == "interrupted" ? 130 : 3;
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"molten: viscous and lava particle fluids (Clavet 2005, seed field, SPH)"};
  app.require_subcommand(1);

  std::string file;
  std::vector<std::string> sets;
  std::string outDir;
  int frames = 0, threads = 0;
  bool preview = false;

  CLI::App* run = app.add_subcommand("run", "simulate a scene file and write a cache of PLY frames");
  run->add_option("scene", file, "scene file (JSON)")->required();
  run->add_option("-o,--output", outDir, "output directory (default: the scene's output.directory)");
  run->add_option("--frames", frames, "number of frames (default: the scene's time.frames)")->check(kPositive);
  run->add_option("--threads", threads, "worker threads (default: all cores)")->check(kNonNegative);
  run->add_option("--set", sets, "override a scene key, e.g. --set model.radius=0.12 or --set colliders.0.friction=0 (repeatable)");
  run->add_flag("--preview", preview, "render preview PNGs and a film into OUTPUT/preview");
  bool resume = false, resumeChanged = false;
  run->add_flag("--resume", resume, "continue an interrupted or diverged run from its last checkpoint");
  run->add_flag("--resume-changed", resumeChanged,
                "like --resume, but allow a changed scene (e.g. more substeps after a divergence)");
  std::string checkpointEvery;
  run->add_option("--checkpoint-every", checkpointEvery,
                  "a checkpoint every N frames (and always after the last), or auto (0): as often as keeps checkpoints "
                  "within 2.5 % of the run (default: the scene's output.checkpoint_every, auto)")
      ->check(kCheckpointInterval);
  bool overwrite = false, strict = false;
  double maxParticles = 0.0;
  run->add_flag("--overwrite", overwrite, "replace a cache already in the output directory (its frames are removed "
                                           "once the new manifest is written)");

  CLI::App* validate = app.add_subcommand("validate", "check a scene file without running it (everything run checks)");
  validate->add_option("scene", file, "scene file (JSON)")->required();
  validate->add_option("--set", sets, "override a scene key (repeatable)");
  validate->add_option("--frames", frames, "number of frames to check the particle budget for")->check(kPositive);
  for (CLI::App* c : {run, validate}) {
    c->add_flag("--strict", strict, "treat warnings (fill points inside a solid collider) as errors");
    c->add_option("--max-particles", maxParticles, "particle budget: refuse scenes estimated above this many "
                                                   "(default: the scene's max_particles, else 5e7 or 80 % of RAM)")
        ->check(kPositive);
  }

  std::string cache;
  CLI::App* info = app.add_subcommand("info", "describe a cache directory");
  info->add_option("cache", cache, "cache directory")->required();

  // render: preview PNGs (and a film) from a cache
  std::string renderOut, attribute, film, frameSpan;
  int width = 0, height = 0;
  CLI::App* render = app.add_subcommand("render", "render preview PNGs (and optionally a film) from a cache directory");
  render->add_option("cache", cache, "cache directory (manifest.json and frame_NNNN.ply)")->required();
  render->add_option("-o,--output", renderOut, "directory for the PNGs (default: CACHE/preview)");
  render->add_option("--attribute", attribute, "colour by: age, temperature or speed (default: age)");
  render->add_option("--width", width, "image width in pixels (default 640)")->check(kPositive);
  render->add_option("--height", height, "image height in pixels (default 360)")->check(kPositive);
  render->add_option("--film", film, "also encode this MP4 (H.264, the cache's fps; needs ffmpeg)");
  render->add_option("--frames", frameSpan, "frames A:B, A:, :B or A (default: all written)");
  render->add_option("--threads", threads, "worker threads (default: all cores)")->check(kNonNegative);
  bool force = false, surface = false;
  render->add_flag("--force", force, "render every frame again, even those this job already rendered");
  render->add_flag("--surface", surface, "draw each frame's surface (OpenVDB level set, as molten mesh) instead of spheres (3D)");

  // mesh: surface meshes (and optionally VDB level sets) from a cache
  std::string meshOut, meshFrames;
  double meshRadius = 0.0, meshVoxel = 0.0;
  bool levelSets = false;
  CLI::App* mesh = app.add_subcommand("mesh", "surface meshes (binary PLY, particle attributes on the vertices) from a 3D cache");
  mesh->add_option("cache", cache, "cache directory (manifest.json and frame_NNNN.ply or .vdb)")->required();
  mesh->add_option("-o,--output", meshOut, "directory for surface_NNNN.ply (default: CACHE/mesh)");
  mesh->add_option("--radius", meshRadius, "sphere radius per particle, m (default: 1.5 x the particle spacing)")->check(kPositive);
  mesh->add_option("--voxel", meshVoxel, "voxel size, m (default: 2/3 of the particle spacing)")->check(kPositive);
  mesh->add_option("--frames", meshFrames, "frames A:B, A:, :B or A (default: all written)");
  mesh->add_flag("--vdb", levelSets, "also write each frame's level set as surface_NNNN.vdb");
  mesh->add_option("--threads", threads, "worker threads (default: all cores)")->check(kNonNegative);
  mesh->add_flag("--force", force, "mesh every frame again, even those this job already meshed");

  // probe: the front of a release per frame, from a cache
  std::string probeAxis = "x", probeFrames;
  molten::ProbeOptions probeOptions;
  bool probeCsv = false;
  CLI::App* probe = app.add_subcommand("probe", "per frame: time, particle count and the front (max coordinate or radial distance)");
  probe->add_option("cache", probeOptions.cache, "cache directory (manifest.json and frame_NNNN.ply or .vdb)")->required();
  probe->add_option("--axis", probeAxis, "front along this axis: its largest coordinate (default x)")->check(CLI::IsMember({"x", "y", "z"}));
  probe->add_flag("--radial", probeOptions.radial, "front = largest horizontal distance from --center (axisymmetric releases)");
  probe->add_option("--center", probeOptions.center, "radial centre x,y[,z] in m (default: the first frame's centroid)")->delimiter(',');
  probe->add_option("--quantile", probeOptions.quantile, "use this quantile of the particles instead of the max, e.g. 0.99 (default 1)");
  probe->add_option("--frames", probeFrames, "frames A:B, A:, :B or A (default: all written)");
  probe->add_flag("--csv", probeCsv, "comma-separated output instead of an aligned table");

  app.add_subcommand("keys", "print the reference of model keys (units, ranges, defaults)");
  molten_cli::WedgeCommand* wedge = molten_cli::addWedgeCommand(app);  // wedges (docs/wedges.md)

  CLI11_PARSE(app, argc, argv);

  if (molten_cli::wedgeParsed(wedge)) return molten_cli::runWedgeCommand(wedge);
  if (maxParticles > 0.0) sets.push_back(fmt::format("max_particles={}", maxParticles));
  if (run->parsed()) {
    molten::RunOptions options;
    options.overwrite = overwrite;
    options.strict = strict;
    if (!outDir.empty()) options.outputDirectory = outDir;
    if (frames > 0) options.frames = frames;
    options.threads = threads;
    options.preview = preview;
    options.resume = resume || resumeChanged;
    options.resumeChanged = resumeChanged;
    options.overrides = sets;
    if (!checkpointEvery.empty()) options.checkpointEvery = checkpointInterval(checkpointEvery);
    return runCommand(file, sets, options);
  }
  if (validate->parsed()) {
    auto scene = molten::loadScene(file, sets);
    if (!scene) return fail(scene.error().message);
    molten::RunOptions options;
    options.strict = strict;
    if (frames > 0) options.frames = frames;
    auto warnings = molten::checkRun(scene.value(), options);
    if (!warnings) return fail(warnings.error().message);
    for (const std::string& w : warnings.value()) fmt::print(stderr, "molten: warning: {}\n", w);
    fmt::print("{}: valid ({}D, model {}, {} emitters, {} colliders, {} frames)\n", file,
               scene->dimension, molten::modelName(scene->model), scene->emitters.size(), scene->colliders.size(),
               scene->time.frames);
    return 0;
  }
  if (info->parsed()) {
    auto text = molten::describeCache(cache);
    if (!text) return fail(text.error().message);
    fmt::print("{}", text.value());
    return 0;
  }
  if (render->parsed()) {
    molten::RenderOptions options;
    options.cache = cache;
    options.threads = threads;
    if (!renderOut.empty()) options.outputDirectory = renderOut;
    if (!attribute.empty()) options.overrides.attribute = attribute;
    if (width > 0) options.overrides.width = width;
    if (height > 0) options.overrides.height = height;
    if (!film.empty()) options.film = film;
    if (!frameSpan.empty()) options.frames = frameSpan;
    options.force = force;
    options.surface = surface;
    options.progress = frameProgress("render");
    auto done = molten::renderCache(options);
    if (!done) return fail(done.error().message);
    fmt::print("rendered frames {}..{} -> {}{}\n", done->firstFrame, done->lastFrame, done->directory,
               skippedNote(done->skipped));
    if (!done->film.empty()) fmt::print("film: {}\n", done->film);
    if (!done->warning.empty()) fmt::print(stderr, "molten: warning: {}\n", done->warning);
    return 0;
  }
  if (mesh->parsed()) {
    molten::MeshOptions options;
    options.cache = cache;
    options.threads = threads;
    options.levelSets = levelSets;
    if (!meshOut.empty()) options.outputDirectory = meshOut;
    if (meshRadius > 0) options.radius = meshRadius;
    if (meshVoxel > 0) options.voxel = meshVoxel;
    if (!meshFrames.empty()) options.frames = meshFrames;
    options.force = force;
    options.progress = frameProgress("mesh");
    auto done = molten::meshCache(options);
    if (!done) return fail(done.error().message);
    fmt::print("meshed frames {}..{} -> {} ({:.2f} s/frame; last frame {} vertices, {} triangles){}\n",
               done->firstFrame, done->lastFrame, done->directory, done->secondsPerFrame, done->vertices,
               done->triangles, skippedNote(done->skipped));
    return 0;
  }
  if (probe->parsed()) {
    probeOptions.axis = int(probeAxis[0] - 'x');
    if (!probeFrames.empty()) probeOptions.frames = probeFrames;
    auto result = molten::probeCache(probeOptions);
    if (!result) return fail(result.error().message);
    fmt::print("{}", molten::formatProbe(result.value(), probeOptions, probeCsv));
    return 0;
  }
  fmt::print("{}", molten::sceneKeyReference());
  return 0;
}
