#include "pipeline/run.h"

#include <chrono>
#include <filesystem>
#include <system_error>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "core/parallel.h"
#include "io/atomic_file.h"
#include "io/strict_json.h"
#include "io/ply.h"
#include "pipeline/cache_frames.h"
#include "pipeline/preview_hook.h"
#include "scene/simulation.h"
#include "vdb/vdb.h"

#ifndef MOLTEN_VERSION
#define MOLTEN_VERSION "dev"
#endif

namespace molten {
namespace fs = std::filesystem;

std::string frameFileName(int frame) { return fmt::format("frame_{:04d}.ply", frame); }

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

struct Manifest {
  nlohmann::json json;
  std::string path;
  Status write() const { return writeFileAtomic(path, json.dump(2) + "\n"); }
};

template <int D>
Result<RunSummary> runDimension(const Scene& scene, const RunOptions& options, const ProgressSink& progress) {
  const std::string dir = options.outputDirectory.value_or(scene.output.directory);
  const int frames = options.frames.value_or(scene.time.frames);
  const auto started = Clock::now();
  Simulation<D> sim(scene);
  std::unique_ptr<PreviewSession> preview;
  if (scene.output.preview || options.preview) {
    auto made = makePreviewSession(scene, dir);
    if (!made) return made.error();
    preview = std::move(made.value());
  }
  Manifest manifest{nlohmann::json::object(), (fs::path(dir) / "manifest.json").string()};
  manifest.json["molten_version"] = MOLTEN_VERSION;
  manifest.json["scene_file"] = scene.file;
  manifest.json["scene"] = scene.source;
  manifest.json["dimension"] = D;
  manifest.json["fps"] = scene.time.fps;
  manifest.json["frames_planned"] = frames;
  manifest.json["format"] = scene.output.format;
  manifest.json["frames"] = nlohmann::json::array();
  manifest.json["status"] = "running";
  if (Status s = manifest.write(); !s) return s.error();

  RunSummary summary;
  summary.directory = dir;
  for (int f = 1; f <= frames; ++f) {
    const auto frameStart = Clock::now();
    const FrameReport report = sim.advanceFrame();
    if (!report.finite) {
      summary.status = "diverged";
      summary.message = fmt::format(
          "the simulation diverged (non-finite values) during frame {}; frames 1..{} in {} are intact. "
          "Lower the time step (time.substeps) or the stiffness and run again.",
          f, f - 1, dir);
      break;
    }
    ParticleFrame frame = frameFromParticles(sim.particles());
    frame.comments.push_back(fmt::format("frame {}", f));
    frame.comments.push_back(fmt::format("time {}", sim.time()));
    const std::string file = cacheFrameFileName(f, scene.output.format);  // frame_NNNN.ply or .vdb
    if (Status s = writeCacheFrame((fs::path(dir) / file).string(), frame, scene.output.format); !s) return s.error();
    if (preview)
      if (Status s = preview->addFrame(f, frame); !s) return s.error();
    const double wall = seconds(frameStart, Clock::now());
    manifest.json["frames"].push_back({{"frame", f}, {"file", file}, {"time", sim.time()},
                                       {"particles", report.particles}, {"steps", report.steps},
                                       {"wall_s", wall}, {"max_speed", report.maxSpeed},
                                       {"mean_neighbors", report.last.meanNeighbors},
                                       {"max_density_error", report.maxDensityError}});
    summary.framesWritten = f;
    summary.steps = sim.steps();
    manifest.json["frames_written"] = f;
    if (Status s = manifest.write(); !s) return s.error();
    if (progress) {
      RunProgress p;
      p.frame = f;
      p.frames = frames;
      p.particles = report.particles;
      p.elapsedSeconds = seconds(started, Clock::now());
      p.stepsPerSecond = double(sim.steps()) / std::max(p.elapsedSeconds, 1e-9);
      p.etaSeconds = p.elapsedSeconds / f * (frames - f);
      p.meanNeighbors = report.last.meanNeighbors;
      p.maxSpeed = report.maxSpeed;
      progress(p);
    }
    if (options.stop && options.stop->load() && f < frames) {
      summary.status = "interrupted";
      summary.message = fmt::format(
          "interrupted after frame {}; frames 1..{} in {} are complete. Run again to recompute, or "
          "render what is there with `molten render {}`.", f, f, dir, dir);
      break;
    }
  }
  if (summary.status.empty()) summary.status = "complete";
  summary.wallSeconds = seconds(started, Clock::now());
  summary.particles = sim.particles().size();
  summary.particleStepsPerSecond = 0.0;
  if (preview && summary.framesWritten > 0) {
    auto film = preview->finish(scene.time.fps);
    if (!film) return film.error();
    summary.film = film.value();
  }
  manifest.json["status"] = summary.status;
  if (!summary.message.empty()) manifest.json["message"] = summary.message;
  manifest.json["timings"] = {{"wall_s", summary.wallSeconds}, {"steps", summary.steps},
                              {"steps_per_s", summary.steps / std::max(summary.wallSeconds, 1e-9)}};
  if (Status s = manifest.write(); !s) return s.error();
  return summary;
}

}  // namespace

Result<RunSummary> runScene(const Scene& scene, const RunOptions& options, const ProgressSink& progress) {
  const std::string dir = options.outputDirectory.value_or(scene.output.directory);
  if (scene.output.format == "vdb" && !vdbAvailable())
    return Error{fmt::format("{}: output.format: {}", scene.file, vdbUnavailableMessage("\"vdb\"")) };
  if (Status s = prepareDirectory(dir); !s) return s.error();
  ThreadLimit limit(options.threads);
  return scene.dimension == 2 ? runDimension<2>(scene, options, progress)
                              : runDimension<3>(scene, options, progress);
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
