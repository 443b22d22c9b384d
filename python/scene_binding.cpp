// molten.Scene, molten.load_scene, molten.parse_scene: strict scene files, validated on load, and
// Scene.run, the same run loop as `molten run` (PLY frames + manifest.json).
#include <atomic>
#include <optional>

#include <pybind11/stl.h>

#include "bindings.h"
#include "io/strict_json.h"
#include "pipeline/probe.h"
#include "pipeline/run.h"
#include "scene/scene.h"

namespace molten::python {
namespace {

py::dict summaryDict(const RunSummary& s) {
  py::dict d;
  d["directory"] = s.directory;
  d["frames_written"] = s.framesWritten;
  d["steps"] = s.steps;
  d["particles"] = s.particles;
  d["wall_s"] = s.wallSeconds;
  d["status"] = s.status;
  d["message"] = s.message;
  d["checkpoint_frame"] = s.checkpointFrame;
  d["film"] = s.film;
  d["warnings"] = s.warnings;
  return d;
}

py::dict progressDict(const RunProgress& p) {
  py::dict d;
  d["frame"] = p.frame;
  d["frames"] = p.frames;
  d["particles"] = p.particles;
  d["elapsed_s"] = p.elapsedSeconds;
  d["eta_s"] = p.etaSeconds;
  d["steps_per_s"] = p.stepsPerSecond;
  d["front_m"] = p.front;
  d["emitted_volume_m3"] = p.emittedVolume;
  d["requested_volume_m3"] = p.requestedVolume;
  if (p.thermal) d["solid_fraction"] = p.solidFraction;
  if (!p.shortfall.empty()) d["emission_shortfall"] = p.shortfall;
  return d;
}

/// Runs with the GIL released; the progress callback (if any) gets the GIL back for each frame
/// and stops the run after that frame by returning False. Its exceptions are re-raised at the end.
py::dict runScenePy(const Scene& scene, const std::string& outputDir, std::optional<int> frames, int threads,
                    const py::object& progress, bool overwrite, std::optional<int> checkpointEvery) {
  if (frames && *frames < 1) throw MoltenError("Scene.run: frames must be >= 1");
  if (checkpointEvery && *checkpointEvery < 0) throw MoltenError("Scene.run: checkpoint_every must be >= 0 (0: auto)");
  if (threads < 0) throw MoltenError("Scene.run: threads must be >= 0");
  std::atomic<bool> stop{false};
  std::optional<py::error_already_set> callbackError;
  RunOptions options;
  options.outputDirectory = outputDir;
  options.frames = frames;
  options.threads = threads;
  options.overwrite = overwrite;
  options.checkpointEvery = checkpointEvery;
  options.stop = &stop;
  ProgressSink sink;
  if (!progress.is_none())
    sink = [&](const RunProgress& p) {
      py::gil_scoped_acquire gil;
      try {
        const py::object answer = progress(progressDict(p));
        if (!answer.is_none() && !answer.cast<bool>()) stop = true;
      } catch (py::error_already_set& e) {
        callbackError.emplace(std::move(e));
        stop = true;
      }
    };
  std::optional<Result<RunSummary>> result;
  {
    py::gil_scoped_release release;
    result.emplace(runScene(scene, options, sink));
  }
  if (callbackError) throw *callbackError;
  return summaryDict(unwrap(std::move(*result)));
}

Scene parseSceneText(const std::string& text, const std::string& file) {
  nlohmann::json root;
  try {
    root = parseJsonText(text, file);
  } catch (const SettingsError& e) {
    throw MoltenError(e.what());
  }
  return unwrap(parseScene(root, file));
}

}  // namespace

void bindScene(py::module_& m) {
  py::class_<Scene>(m, "Scene", "A validated scene file (see docs/scenes.md); immutable from Python.")
      .def_readonly("file", &Scene::file)
      .def_readonly("name", &Scene::name)
      .def_readonly("dimension", &Scene::dimension)
      .def_property_readonly("model", [](const Scene& s) { return std::string(modelName(s.model)); })
      .def_readonly("particle_spacing", &Scene::particleSpacing)
      .def_readonly("density", &Scene::density)
      .def_property_readonly("fps", [](const Scene& s) { return s.time.fps; })
      .def_property_readonly("frames", [](const Scene& s) { return s.time.frames; })
      .def_property_readonly("substeps", [](const Scene& s) { return s.time.substeps; })
      .def_property_readonly("output_directory", [](const Scene& s) { return s.output.directory; })
      .def_property_readonly("json", [](const Scene& s) { return s.source.dump(); },
                             "the scene as JSON text, overrides applied")
      .def("run", &runScenePy, py::arg("output_dir"), py::arg("frames") = py::none(), py::arg("threads") = 0,
           py::arg("progress") = py::none(), py::arg("overwrite") = false, py::arg("checkpoint_every") = py::none(),
           "Runs the scene to output_dir like `molten run` and returns the summary as a dict.\n"
           "progress(dict) is called after each frame; returning False stops after that frame.\n"
           "A directory holding another cache is refused unless overwrite=True (which replaces it whole).\n"
           "checkpoint_every overrides output.checkpoint_every (N frames, 0: auto).")
      .def("__repr__", [](const Scene& s) {
        return "<molten.Scene '" + s.name + "' " + std::to_string(s.dimension) + "D " + std::string(modelName(s.model)) + ">";
      });

  m.def("load_scene",
        [](const std::string& path, const std::vector<std::string>& overrides) {
          return unwrap(loadScene(path, overrides));
        },
        py::arg("path"), py::arg("overrides") = std::vector<std::string>{},
        "Loads and validates a scene file; overrides are 'a.b=value' strings as for `molten run --set`.");
  m.def("probe",
        [](const std::string& cache, const std::string& axis, bool radial, std::vector<double> center,
           double quantile, std::optional<std::string> frames) {
          if (axis != "x" && axis != "y" && axis != "z") throw MoltenError("probe: axis must be 'x', 'y' or 'z'");
          ProbeOptions o;
          o.cache = cache;
          o.axis = axis[0] - 'x';
          o.radial = radial;
          o.center = std::move(center);
          o.quantile = quantile;
          o.frames = std::move(frames);
          const ProbeResult r = unwrap(probeCache(o));
          py::list rows;
          for (const ProbeRow& row : r.rows)
            rows.append(py::dict(py::arg("frame") = row.frame, py::arg("time") = row.time,
                                 py::arg("particles") = row.particles, py::arg("front") = row.front));
          return rows;
        },
        py::arg("cache"), py::arg("axis") = "x", py::arg("radial") = false, py::arg("center") = std::vector<double>{},
        py::arg("quantile") = 1.0, py::arg("frames") = py::none(),
        "The front of a release per frame of a cache, like `molten probe`: a list of dicts with frame,\n"
        "time (s), particles and front (m; the largest coordinate along axis, or with radial=True the\n"
        "largest horizontal distance from center, default the first frame's centroid).");
  m.def("parse_scene", &parseSceneText, py::arg("text"), py::arg("file") = "<string>",
        "Validates a scene given as JSON text (errors name `file`).");
}

}  // namespace molten::python
