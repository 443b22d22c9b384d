#include "pipeline/run.h"

#include <chrono>
#include <filesystem>
#include <limits>
#include <optional>
#include <system_error>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "core/parallel.h"
#include "io/atomic_file.h"
#include "core/attributes.h"
#include "io/strict_json.h"
#include "io/ply.h"
#include "pipeline/cache_directory.h"
#include "pipeline/cache_frames.h"
#include "pipeline/cache_writer.h"
#include "pipeline/preview_hook.h"
#include "scene/budget.h"
#include "sim/simulation.h"
#include "vdb/vdb.h"

#ifndef MOLTEN_VERSION
#define MOLTEN_VERSION "dev"
#endif

namespace molten {
namespace fs = std::filesystem;

std::string frameFileName(int frame) { return cacheFrameFileName(frame, "ply"); }

namespace {

using Clock = std::chrono::steady_clock;
double seconds(Clock::time_point a, Clock::time_point b) { return std::chrono::duration<double>(b - a).count(); }

Status prepareDirectory(const std::string& dir) {
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) return Error{fmt::format("{}: cannot create output directory ({})", dir, ec.message())};
  const std::string probe = (fs::path(dir) / ".molten_write_test").string();
  if (Status s = writeFileAtomic(probe, "ok"); !s) return Error{fmt::format("{}: output directory is not writable", dir)};
  fs::remove(probe, ec);
  return okStatus();
}

constexpr const char* kCheckpoint = "checkpoint.bin";

nlohmann::json newManifest(const Scene& scene, int dimension, int frames) {
  nlohmann::json m = nlohmann::json::object();
  m["molten_version"] = MOLTEN_VERSION;
  m["scene_file"] = scene.file;
  // Where the scene's data files (DEMs, meshes) are found from any working directory (molten render).
  std::error_code ec;
  const fs::path directory = fs::absolute(fs::path(scene.file).parent_path(), ec);
  if (!ec) m["scene_directory"] = directory.lexically_normal().string();
  m["scene"] = scene.source;
  m["dimension"] = dimension;
  m["fps"] = scene.time.fps;
  m["frames_planned"] = frames;
  m["format"] = scene.output.format;
  m["frames"] = nlohmann::json::array();
  m["frames_written"] = 0;
  m["status"] = "running";
  return m;
}

/// Restores the simulation and manifest of an earlier run in dir; returns the frames it had.
template <int D>
Result<int> resumeRun(const Scene& scene, const RunOptions& options, const std::string& dir,
                      Simulation<D>& sim, ManifestFile& manifest) {
  try {
    manifest.json = readJsonFile(manifest.path);
  } catch (const SettingsError& e) {
    return Error{fmt::format("--resume: {}", e.what())};
  }
  const bool changed = manifest.json.value("scene", nlohmann::json()) != scene.source;
  if (changed && !options.resumeChanged)
    return Error{fmt::format("--resume: the scene differs from the one that wrote {}; add --resume-changed to "
                             "continue with the new settings anyway", dir)};
  const std::string path = (fs::path(dir) / kCheckpoint).string();
  std::error_code ec;
  if (!fs::exists(path, ec)) return Error{fmt::format("{}: no checkpoint to resume from", path)};
  auto bytes = readFileBytes(path);
  if (!bytes) return bytes.error();
  if (Status s = sim.loadCheckpoint(*bytes, path, !changed); !s) return s.error();
  const int done = sim.frame();
  auto& list = manifest.json["frames"];
  if (!list.is_array()) list = nlohmann::json::array();
  while (!list.empty() && list.back().value("frame", 0) > done) list.erase(list.size() - 1);
  // Frames the checkpoint covers but the manifest lost (an older molten wrote the checkpoint
  // first): listed again from their files.
  const std::string format = manifest.json.value("format", scene.output.format);
  for (int f = list.empty() ? 1 : list.back().value("frame", 0) + 1; f <= done; ++f) {
    const std::string file = cacheFrameFileName(f, format);
    auto frame = readCacheFrame((fs::path(dir) / file).string());
    if (!frame) return Error{fmt::format("--resume: frame {} is in the checkpoint but {} is unreadable ({})", f, file,
                                         frame.error().message)};
    list.push_back({{"frame", f}, {"file", file}, {"particles", frame->count}, {"recovered", true}});
  }
  manifest.json["frames_written"] = done;
  manifest.json["status"] = "running";
  manifest.json["resumed_at"] = done;
  manifest.json["scene"] = scene.source;
  return done;
}

/// Frame f's manifest entry (the writer adds its file name).
nlohmann::json frameEntry(const FrameReport& report, const FlowReport& flow, int f, double time, double wall,
                          bool thermal) {
  nlohmann::json entry = frameReportJson(report);
  entry["frame"] = f;
  entry["time"] = time;
  entry["wall_s"] = wall;
  entry["front_m"] = flow.front;
  entry["emitted_volume_m3"] = flow.emittedVolume;
  entry["requested_volume_m3"] = flow.requestedVolume;
  if (thermal) {
    entry["solid_fraction"] = flow.solidFraction;
    entry["mean_temperature_k"] = flow.meanTemperature;
  }
  if (!flow.shortfall.empty()) entry["emission_shortfall"] = flow.shortfall;
  return entry;
}

/// What the writer needs of frame f, copied so that the simulation can go on: the particles'
/// columns and the entry; the checkpoint bytes are added by the caller when one is due.
template <int D>
FrameOutput captureFrame(const Simulation<D>& sim, const FrameReport& report, const FlowReport& flow, int f,
                         double wall) {
  FrameOutput out;
  out.frame = f;
  out.particles = frameFromParticles(sim.particles());
  out.particles.comments.push_back(fmt::format("frame {}", f));
  out.particles.comments.push_back(fmt::format("time {}", sim.time()));
  out.entry = frameEntry(report, flow, f, sim.time(), wall, sim.scene().thermal.has_value());
  return out;
}

/// Run-level figures of the models that report solver numerics (SPH): worst and mean density errors,
/// iterations per sub-step, the smallest step, over every frame in the manifest (resumed runs too).
void writeSolverSummary(nlohmann::json& m) {
  long subSteps = 0, pressure = 0, viscosity = 0;
  double worstMax = 0.0, worstMean = 0.0, minDt = std::numeric_limits<double>::infinity(), residual = 0.0;
  int worstFrame = 0;
  for (const auto& f : m["frames"]) {
    subSteps += f.value("sub_steps", 0L);
    pressure += f.value("pressure_iterations", 0L);
    viscosity += f.value("viscosity_iterations", 0L);
    if (f.value("max_density_error", 0.0) > worstMax) { worstMax = f.value("max_density_error", 0.0); worstFrame = f.value("frame", 0); }
    worstMean = std::max(worstMean, f.value("mean_density_error", 0.0));
    if (f.value("min_dt", 0.0) > 0.0) minDt = std::min(minDt, f.value("min_dt", 0.0));
    residual = std::max(residual, f.value("viscosity_residual", 0.0));
  }
  if (subSteps == 0) { m.erase("solver"); return; }
  m["solver"] = {{"sub_steps", subSteps}, {"min_dt", minDt},
                 {"pressure_iterations_per_sub_step", double(pressure) / double(subSteps)},
                 {"viscosity_iterations_per_sub_step", double(viscosity) / double(subSteps)},
                 {"worst_max_density_error", worstMax}, {"worst_max_density_error_frame", worstFrame},
                 {"worst_mean_density_error", worstMean}, {"worst_viscosity_residual", residual}};
}

RunProgress progressAt(int f, int first, int frames, long steps, Clock::time_point started,
                       const FrameReport& report, const FlowReport& flow, bool thermal) {
  RunProgress p;
  p.front = flow.front;
  p.solidFraction = flow.solidFraction;
  p.emittedVolume = flow.emittedVolume;
  p.requestedVolume = flow.requestedVolume;
  p.shortfall = flow.shortfall;
  p.thermal = thermal;
  p.frame = f;
  p.frames = frames;
  p.particles = report.particles;
  p.elapsedSeconds = seconds(started, Clock::now());
  p.stepsPerSecond = double(steps) / std::max(p.elapsedSeconds, 1e-9);
  p.etaSeconds = p.elapsedSeconds / (f - first + 1) * (frames - f);
  p.meanNeighbors = report.last.meanNeighbors;
  p.maxSpeed = report.maxSpeed;
  p.subSteps = report.subSteps;
  if (report.subSteps > 0) {
    p.pressureIterations = double(report.pressureIterations) / report.subSteps;
    p.viscosityIterations = double(report.viscosityIterations) / report.subSteps;
    p.maxDensityError = report.maxDensityError;
  }
  return p;
}

/// What to change after a divergence, from its cause: the thermal stage's refusal says it itself;
/// a non-finite thermal attribute points at the heat step; anything else at the model's step.
std::string divergenceAdvice(const std::string& why) {
  if (why.find("thermal.time_scale") != std::string::npos) return "Change the scene as it says";
  for (const char* a : {kTemperature, kMeltFraction, kEnthalpyResidual, kViscosity, kYieldStress})
    if (why.rfind(fmt::format("non-finite {} ", a), 0) == 0) return "Lower thermal.time_scale or the time step (time.substeps)";
  return "Lower the time step (time.substeps) or the stiffness";
}

std::string resumeHint(const Scene& scene, const std::string& dir) {
  return fmt::format("molten run {} -o {} --resume", scene.file, dir);
}

std::string divergedMessage(const Scene& scene, const std::string& dir, const std::string& why, int f, int first,
                            int checkpoint) {
  const std::string advice = divergenceAdvice(why);
  if (f == first)
    return fmt::format("the simulation diverged ({}) during frame {}; no new frame was written. {} and run again.",
                       why, f, advice);
  if (checkpoint < 1)
    return fmt::format("the simulation diverged ({}) during frame {}; frames 1..{} in {} are intact but none has a "
                       "checkpoint yet. {} and run again.", why, f, f - 1, dir, advice);
  return fmt::format("the simulation diverged ({}) during frame {}; frames 1..{} in {} are intact. {}, then continue "
                     "from frame {} (the last checkpoint) with `{} --resume-changed`, or run again.",
                     why, f, f - 1, dir, advice, checkpoint, resumeHint(scene, dir));
}

/// A failed write (disk full, a directory in the way) stops the run; what is on disk stays usable.
Error writeFailed(const Scene& scene, const std::string& dir, const Error& error, const CacheWriter& writer) {
  const int written = writer.framesWritten(), checkpoint = writer.checkpointFrame();
  const std::string kept = written > 0 ? fmt::format("frames 1..{} in {} are complete", written, dir)
                                       : fmt::format("no frame was written to {}", dir);
  const std::string next = checkpoint > 0 ? fmt::format("continue from frame {} with `{}`", checkpoint,
                                                        resumeHint(scene, dir))
                                          : std::string("run again (no checkpoint yet)");
  return Error{fmt::format("{}; the run stopped: {}. Fix the cause, then {}.", error.message, kept, next)};
}

/// Seconds the run's thread gave to output (copying frames and checkpoints, waiting for the
/// writer), against the writer thread's own.
struct OutputClock {
  double capture = 0.0, checkpoint = 0.0, wait = 0.0;
  void waited(Clock::time_point from) { wait += seconds(from, Clock::now()); }
  double total() const { return capture + checkpoint + wait; }
};

/// The run's side of the writer: waits until the previous frame is on disk, copies this one (and
/// the checkpoint, when the schedule says so), hands it over.
struct OutputLane {
  OutputLane(CacheWriter& w, int every) : writer(w), schedule(every) {}
  CacheWriter& writer;
  CheckpointSchedule schedule;
  OutputClock clock;
  bool checkpointInFlight = false;
  Clock::time_point mark = Clock::now();  // the last call

  template <int D>
  Status queue(const Simulation<D>& sim, const FrameReport& report, const FlowReport& flow, int f, double wall,
               bool last) {
    auto t = Clock::now();
    const Status idle = writer.waitIdle();
    clock.waited(t);
    if (!idle) return idle;
    if (checkpointInFlight) schedule.written(writer.times().lastCheckpoint);
    t = Clock::now();
    FrameOutput out = captureFrame(sim, report, flow, f, wall);
    clock.capture += seconds(t, Clock::now());
    schedule.ran(seconds(mark, Clock::now()));
    mark = Clock::now();
    checkpointInFlight = schedule.due(f, last);
    if (checkpointInFlight) {
      t = Clock::now();
      out.checkpoint = temporaryPath(writer.checkpointPath());
      if (Status s = sim.streamCheckpoint(out.checkpoint, writer.checkpointPath()); !s) {
        std::error_code ec;
        fs::remove(out.checkpoint, ec);
        return s;
      }
      const double copy = seconds(t, Clock::now());
      clock.checkpoint += copy;
      schedule.checkpointed(copy);
    }
    writer.submit(std::move(out));
    return okStatus();
  }
};

nlohmann::json timingsJson(double wall, long steps, const OutputClock& run, const CacheWriterTimes& writer) {
  return {{"wall_s", wall}, {"steps", steps}, {"steps_per_s", steps / std::max(wall, 1e-9)},
          {"output_s", run.capture + run.checkpoint + run.wait},
          {"output", {{"frame_copy_s", run.capture}, {"checkpoint_copy_s", run.checkpoint},
                      {"writer_wait_s", run.wait}, {"writer_frames_s", writer.frames},
                      {"writer_previews_s", writer.previews}, {"writer_manifests_s", writer.manifests},
                      {"writer_checkpoints_s", writer.checkpoints}, {"checkpoints", writer.checkpointCount}}}};
}

template <int D>
Result<RunSummary> runDimension(const Scene& scene, const RunOptions& options, const ProgressSink& progress,
                                const std::vector<std::string>& earlier) {
  const std::string dir = options.outputDirectory.value_or(scene.output.directory);
  const int frames = options.frames.value_or(scene.time.frames);
  const auto started = Clock::now();
  Simulation<D> sim(scene);
  ManifestFile manifest{newManifest(scene, D, frames), (fs::path(dir) / "manifest.json").string()};
  int first = 1;
  if (options.resume) {
    auto done = resumeRun(scene, options, dir, sim, manifest);
    if (!done) return done.error();
    first = done.value() + 1;
    manifest.json["frames_planned"] = frames;
  }
  if (!options.overrides.empty()) manifest.json["overrides"] = options.overrides;  // wedges: what made this variant
  std::unique_ptr<PreviewSession> preview;
  if (scene.output.preview || options.preview) {
    auto made = makePreviewSession(scene, dir);
    if (!made) return made.error();
    preview = std::move(made.value());
    preview->continueAfter(first - 1);
  }
  if (Status s = manifest.write(); !s) return s.error();
  if (!options.resume) removeCacheFiles(earlier, {manifest.path});  // --overwrite: the new manifest exists

  RunSummary summary;
  summary.directory = dir;
  const long stepsBefore = sim.steps();
  summary.steps = stepsBefore;
  const int every = options.checkpointEvery.value_or(scene.output.checkpointEvery);
  // The manifest and the preview belong to the writer until finish().
  CacheWriter writer(dir, scene.output.format, preview.get(), manifest, first - 1);
  OutputLane output(writer, every);
  std::pair<int, std::string> diverged{0, ""};  // the frame and why
  for (int f = first; f <= frames; ++f) {
    const auto frameStart = Clock::now();
    const FrameReport report = sim.advanceFrame();
    const double wall = seconds(frameStart, Clock::now());
    if (!report.finite) {
      summary.status = "diverged";
      diverged = {f, report.failure ? report.failure : "non-finite values"};
      break;
    }
    const FlowReport flow = sim.flowReport();
    summary.steps = sim.steps();
    if (progress)
      progress(progressAt(f, first, frames, sim.steps() - stepsBefore, started, report, flow, scene.thermal.has_value()));
    const bool stopping = options.stop && options.stop->load() && f < frames;
    if (Status s = output.queue(sim, report, flow, f, wall, f == frames || stopping); !s)
      return writeFailed(scene, dir, s.error(), writer);
    if (stopping) {
      summary.status = "interrupted";
      summary.message = fmt::format("interrupted after frame {}; frames 1..{} in {} are complete. Continue with `{}`.",
                                    f, f, dir, resumeHint(scene, dir));
      break;
    }
  }
  const auto drain = Clock::now();
  if (Status s = writer.finish(); !s) return writeFailed(scene, dir, s.error(), writer);
  output.clock.waited(drain);
  summary.framesWritten = writer.framesWritten();
  if (diverged.first > 0)
    summary.message = divergedMessage(scene, dir, diverged.second, diverged.first, first, writer.checkpointFrame());
  if (summary.status.empty()) summary.status = "complete";
  summary.wallSeconds = seconds(started, Clock::now());
  summary.particles = sim.particles().size();
  summary.checkpointFrame = writer.checkpointFrame();
  summary.outputSeconds = output.clock.total();
  if (preview && summary.framesWritten > 0) {
    auto film = preview->finish(scene.time.fps);
    if (!film) return film.error();
    summary.film = film.value();
  }
  manifest.json["state_hash"] = fmt::format("{:016x}", stateHash(sim.particles()));  // molten::stateHash, for hosts
  const FlowReport flow = sim.flowReport();  // the run's emission account, at its end
  manifest.json["emitted_volume_m3"] = flow.emittedVolume;
  manifest.json["requested_volume_m3"] = flow.requestedVolume;
  if (flow.shortfall.empty()) manifest.json.erase("emission_shortfall");
  else manifest.json["emission_shortfall"] = flow.shortfall;
  manifest.json["status"] = summary.status;
  if (!summary.message.empty()) manifest.json["message"] = summary.message;
  else manifest.json.erase("message");
  manifest.json["checkpoint_frame"] = summary.checkpointFrame;
  manifest.json["checkpoint_every"] = every > 0 ? nlohmann::json(every) : nlohmann::json("auto");
  writeSolverSummary(manifest.json);
  manifest.json["timings"] = timingsJson(summary.wallSeconds, summary.steps - stepsBefore, output.clock, writer.times());
  if (Status s = manifest.write(); !s) return s.error();
  return summary;
}

}  // namespace

template <int D>
std::vector<std::string> sceneWarnings(const Scene& scene) {
  return Simulation<D>(scene).sceneWarnings();
}

Result<std::vector<std::string>> checkRun(const Scene& scene, const RunOptions& options) {
  if (scene.output.format == "vdb" && !vdbAvailable())
    return Error{fmt::format("{}: output.format: {}", scene.file, vdbUnavailableMessage("\"vdb\"")) };
  if (scene.output.preview || options.preview)
    if (Status s = checkPreviewSettings(scene); !s) return s.error();
  if (options.frames && *options.frames != scene.time.frames)
    if (Status s = checkParticleBudget(scene, *options.frames); !s) return s.error();
  std::vector<std::string> warnings = scene.dimension == 2 ? sceneWarnings<2>(scene) : sceneWarnings<3>(scene);
  if (options.strict && !warnings.empty())
    return Error{fmt::format("{} (an error under --strict)", warnings.front())};
  return warnings;
}

/// What an earlier cache in the directory says of itself, for the refusal.
std::string describeEarlierCache(const std::string& dir) {
  try {
    const nlohmann::json m = readJsonFile((fs::path(dir) / "manifest.json").string());
    return fmt::format(" ({} frames of {})", m.value("frames_written", 0), m.value("scene_file", std::string("?")));
  } catch (const std::exception&) {
    return "";
  }
}

Result<RunSummary> runScene(const Scene& scene, const RunOptions& options, const ProgressSink& progress) {
  const std::string dir = options.outputDirectory.value_or(scene.output.directory);
  auto warnings = checkRun(scene, options);
  if (!warnings) return warnings.error();
  if (options.warning)
    for (const std::string& w : warnings.value()) options.warning(w);
  // A directory another run is writing is refused before anything in it is judged or touched.
  std::optional<CacheLock> lock;
  const auto hold = [&]() -> Status {
    auto l = CacheLock::acquire(dir);
    if (!l) return l.error();
    lock.emplace(std::move(l.value()));
    return okStatus();
  };
  std::error_code ec;
  if (fs::is_directory(dir, ec))
    if (Status s = hold(); !s) return s.error();
  const std::vector<std::string> earlier = options.resume ? std::vector<std::string>{} : cacheFiles(dir);
  if (!earlier.empty() && !options.overwrite)
    return Error{fmt::format("{}: the directory holds another cache{}; add --overwrite to replace it (its frames are "
                             "removed once the new manifest is written), --resume to continue it, or choose another "
                             "directory", dir, describeEarlierCache(dir))};
  if (Status s = prepareDirectory(dir); !s) return s.error();
  if (!lock)
    if (Status s = hold(); !s) return s.error();
  removeStaleTemporaries(dir);
  ThreadLimit limit(options.threads);
  auto summary = scene.dimension == 2 ? runDimension<2>(scene, options, progress, earlier)
                                      : runDimension<3>(scene, options, progress, earlier);
  if (summary) summary->warnings = std::move(warnings.value());
  return summary;
}

Result<std::string> describeCache(const std::string& directory) {
  const fs::path manifestPath = fs::path(directory) / "manifest.json";
  nlohmann::json m;
  try {
    m = readJsonFile(manifestPath.string());
  } catch (const std::exception& e) {
    return Error{fmt::format("{}: not a molten cache ({})", directory, e.what())};
  }
  std::string out = fmt::format("cache {}\n  scene: {}\n  molten {}\n  status: {}\n  frames written: {} of {}\n",
                                directory, m.value("scene_file", "?"), m.value("molten_version", "?"),
                                m.value("status", "?"), m.value("frames_written", 0), m.value("frames_planned", 0));
  if (m.contains("timings")) out += fmt::format("  wall time: {:.2f} s, {:.1f} steps/s\n", m["timings"].value("wall_s", 0.0), m["timings"].value("steps_per_s", 0.0));
  if (m.contains("solver")) {
    const auto& v = m["solver"];
    out += fmt::format("  solver: {} sub-steps (smallest {:.3g} s), {:.1f} pressure + {:.1f} viscosity iterations per "
                       "sub-step, density error max {:.3f} % (frame {}), mean {:.4f} %\n",
                       v.value("sub_steps", 0L), v.value("min_dt", 0.0), v.value("pressure_iterations_per_sub_step", 0.0),
                       v.value("viscosity_iterations_per_sub_step", 0.0), 100.0 * v.value("worst_max_density_error", 0.0),
                       v.value("worst_max_density_error_frame", 0), 100.0 * v.value("worst_mean_density_error", 0.0));
  }
  if (m.contains("timings") && m["timings"].contains("output_s")) {
    const auto& t = m["timings"];
    out += fmt::format("  output: {:.2f} s on the run's thread ({:.1f} % of the run), {} checkpoints\n",
                       t.value("output_s", 0.0), 100.0 * t.value("output_s", 0.0) / std::max(t.value("wall_s", 0.0), 1e-9),
                       t["output"].value("checkpoints", 0));
  }
  if (m.contains("checkpoint_frame"))
    out += fmt::format("  checkpoint: frame {} (every {}; --resume continues from it)\n", m.value("checkpoint_frame", 0),
                       m["checkpoint_every"].is_number() ? std::to_string(m.value("checkpoint_every", 0)) : "auto");
  const int last = m.value("frames_written", 0);
  const std::string format = m.value("format", std::string("ply"));
  out += fmt::format("  format: {}\n", format);
  if (last > 0) {
    auto frame = readCacheFrame((fs::path(directory) / cacheFrameFileName(last, format)).string());
    if (!frame) return frame.error();
    out += fmt::format("  last frame: {} particles; columns:", frame->count);
    for (const PlyColumn& c : frame->columns) out += " " + c.name;
    out += "\n";
  }
  return out;
}

}  // namespace molten
