// SPH throughput on the 3D lava dam break (scenes/lava_dam_break_sph.json: mu = 1e4 Pa s,
// rho = 2700 kg/m^3). One benchmark iteration = one frame (1/24 s simulated, CFL sub-steps inside).
// Counters: wall seconds per simulated second, particle sub-steps per second, iterations per sub-step.
// Arguments: spacing in 0.1 mm (400: 6k particles, 200: 48k, 125: 197k; spacings that divide the
// block, so that no half-empty layer is left against the tank walls), threads, SPlisHSPlasH settings
// (0: molten's defaults; 1: SPlisHSPlasH's default viscosity tolerances, CG relative residual 1e-2
// and at most 100 iterations; 2: those and its CFL rule, dt = 0.5 * 0.4 * diameter / v_max, i.e.
// cfl 0.2 against molten's 0.4), log10 of the viscosity in Pa s (4: the scene's 1e4; 3: 1e3, the
// issue's SPlisHSPlasH figure), pressure solver (0: Gauss-Seidel, molten's default; 1: Jacobi),
// thermal (0: isothermal; 1: a thermal section whose Arrhenius mu is the same 10^log10_mu at the
// start and which gives every particle a Ryerson yield stress, so each sub-step also computes the
// strain rates and the thermal stage runs after each step: the coupled cost against the same run
// isothermal, as a ratio of the two rows; 2: the same cooling 100 times faster, time_scale 100, whose
// cold skin is far more viscous, so the viscosity solve needs more CG iterations).
// Run: build/bench/bench_sph --benchmark_counters_tabular=true [--benchmark_filter=...]
#include <benchmark/benchmark.h>

#include <cmath>
#include <fstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>
#include <sys/resource.h>

#include "core/parallel.h"
#include "sim/simulation.h"

namespace {

/// A run's solver figures summed over the timed frames.
struct SolverTotals {
  long subSteps = 0, pressure = 0, divergence = 0, viscosity = 0;
  double simulated = 0.0;  ///< s
};

/// One frame per benchmark iteration; false (the benchmark skipped with the reason) when a frame
/// is not finite.
bool timeFrames(benchmark::State& state, molten::Simulation<3>& sim, SolverTotals& t) {
  for (auto _ : state) {
    const double t0 = sim.time();
    const molten::FrameReport r = sim.advanceFrame();
    if (!r.finite) {
      state.SkipWithError(r.failure ? r.failure : "non-finite");
      return false;
    }
    t.simulated += sim.time() - t0;
    t.subSteps += r.subSteps;
    t.pressure += r.pressureIterations;
    t.divergence += r.divergenceIterations;
    t.viscosity += r.viscosityIterations;
  }
  return true;
}

void damBreak(benchmark::State& state) {
  const double spacing = 1e-4 * double(state.range(0));
  molten::ThreadLimit limit(int(state.range(1)));
  std::vector<std::string> sets = {"particle_spacing=" + std::to_string(spacing)};
  sets.push_back("model.viscosity=" + std::to_string(std::pow(10.0, double(state.range(3)))));
  if (state.range(2) >= 1) {
    sets.push_back("model.viscosity_tolerance=1e-2");
    sets.push_back("model.max_viscosity_iterations=100");
  }
  if (state.range(2) == 2) sets.push_back("model.cfl=0.2");
  if (state.range(4) == 1) sets.push_back("model.pressure_solver=\"jacobi\"");
  const std::string path = std::string(MOLTEN_SOURCE_DIR) + "/scenes/lava_dam_break_sph.json";
  auto scene = molten::loadScene(path, sets);
  if (scene && state.range(5) >= 1) {
    // The same scene with mu(T) and tau0(T) per particle: basalt-like, 1400 K at the start, 50 K
    // below its liquidus (crystal fraction 0.13, tau0 = 9 Pa; real time: the 0.5 s cool the surface a little).
    nlohmann::json j = nlohmann::json::parse(std::ifstream(path), nullptr, true, true);
    j["model"].erase("viscosity");
    j["particle_spacing"] = spacing;
    j["thermal"] = {{"material", {{"density", 2700.0}, {"viscosity_law", "arrhenius"},
                                  {"reference_viscosity", std::pow(10.0, double(state.range(3)))},
                                  {"reference_temperature", 1400.0}, {"eruption_temperature", 1400.0},
                                  {"liquidus_temperature", 1450.0}, {"yield_law", "ryerson"}}},
                    {"time_scale", state.range(5) == 2 ? 100.0 : 1.0}};
    for (const std::string& set : sets)
      if (set.rfind("model.", 0) == 0 && set.rfind("model.viscosity=", 0) != 0) {
        const auto eq = set.find('=');
        j["model"][set.substr(6, eq - 6)] = nlohmann::json::parse(set.substr(eq + 1));
      }
    scene = molten::parseScene(j, path);
  }
  if (!scene) {
    state.SkipWithError(scene.error().message.c_str());
    return;
  }
  molten::Simulation<3> sim(scene.value());
  sim.advanceFrame();  // the release: boundary sampling and the first, stiffest steps
  SolverTotals t;
  if (!timeFrames(state, sim, t)) return;
  const long subSteps = t.subSteps, pressure = t.pressure, divergence = t.divergence, viscosity = t.viscosity;
  const double simulated = t.simulated;
  const double n = double(sim.particles().size());
  state.counters["particles"] = n;
  if (state.range(5) >= 1) state.counters["solid_fraction"] = sim.thermalReport().solidFraction;
  state.counters["sub_steps_per_frame"] = double(subSteps) / double(state.iterations());
  state.counters["pressure_its_per_sub_step"] = double(pressure) / double(subSteps);
  state.counters["divergence_its_per_sub_step"] = double(divergence) / double(subSteps);
  state.counters["viscosity_its_per_sub_step"] = double(viscosity) / double(subSteps);
  state.counters["simulated_s"] = simulated;
  state.counters["wall_s_per_simulated_s"] =
      benchmark::Counter(simulated, benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
  state.counters["particle_sub_steps_per_s"] = benchmark::Counter(n * double(subSteps), benchmark::Counter::kIsRate);
}

// 12 timed frames (0.5 s: the collapse and the start of the spreading); the 197k rows 3 frames.
// The thermal + yield rows follow their isothermal twins (filter "damBreak/200/2/0/4/0/"), so that
// a run gives the coupled cost as a ratio.
BENCHMARK(damBreak)
    ->ArgNames({"spacing_0.1mm", "threads", "splishsplash", "log10_mu", "jacobi", "thermal"})
    ->Args({400, 1, 0, 4, 0, 0})->Args({400, 2, 0, 4, 0, 0})->Args({400, 2, 0, 4, 0, 1})
    ->Args({200, 1, 0, 4, 0, 0})->Args({200, 2, 0, 4, 0, 0})->Args({200, 2, 0, 4, 0, 1})->Args({200, 2, 0, 4, 0, 2})
    ->Args({200, 2, 1, 4, 0, 0})->Args({200, 2, 0, 3, 0, 0})->Args({200, 2, 0, 3, 1, 0})->Args({200, 2, 1, 3, 0, 0})
    ->Args({200, 2, 2, 3, 0, 0})
    ->Unit(benchmark::kSecond)->Iterations(12)->UseRealTime();
BENCHMARK(damBreak)
    ->ArgNames({"spacing_0.1mm", "threads", "splishsplash", "log10_mu", "jacobi", "thermal"})
    ->Args({125, 2, 0, 3, 0, 0})->Args({125, 2, 0, 3, 1, 0})->Args({125, 2, 1, 3, 0, 0})->Args({125, 2, 2, 3, 0, 0})
    ->Unit(benchmark::kSecond)->Iterations(3)->UseRealTime();

// The dam break matched to SPlisHSPlasH (scenes/benchmarks/sph_dam_break_matched.json) with the
// overrides, 1/200 s frames (one 0.005 s sub-step each at the scene's cap) after one frame of
// release. Counters: seconds and nanoseconds per particle-step, iterations per sub-step, the
// model's bytes per particle by structure (SphModel::memory) and the process's peak RSS.
void measureMatched(benchmark::State& state, std::vector<std::string> overrides) {
  molten::ThreadLimit limit(int(state.range(1)));
  const std::string path = std::string(MOLTEN_SOURCE_DIR) + "/scenes/benchmarks/sph_dam_break_matched.json";
  overrides.push_back("time.fps=200");
  auto scene = molten::loadScene(path, overrides);
  if (!scene) {
    state.SkipWithError(scene.error().message.c_str());
    return;
  }
  molten::Simulation<3> sim(scene.value());
  sim.advanceFrame();
  SolverTotals t;
  if (!timeFrames(state, sim, t)) return;
  const long subSteps = t.subSteps, pressure = t.pressure, divergence = t.divergence, viscosity = t.viscosity;
  const double n = double(sim.particles().size());
  state.counters["particles"] = n;
  state.counters["s_per_sub_step"] =
      benchmark::Counter(double(subSteps), benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
  state.counters["ns_per_particle_step"] =
      benchmark::Counter(n * double(subSteps) * 1e-9, benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
  state.counters["pressure_its"] = double(pressure) / double(subSteps);
  state.counters["divergence_its"] = double(divergence) / double(subSteps);
  state.counters["cg_its"] = double(viscosity) / double(subSteps);
  // The run's peak, before the copy below adds a second model.
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  state.counters["peak_rss_MB"] = double(usage.ru_maxrss) / 1024.0;
  // A model of its own on a copy of the state, for its byte counts.
  molten::ParticleSet<3> particles = sim.particles();
  molten::SphModel<3> model(std::get<molten::SphSettings>(scene.value().model));
  const molten::Vec<3> g{{0.0, 0.0, -9.81}};
  model.step(particles, sim.colliders(), g, 0.005);
  const molten::SphMemory m = model.memory();
  state.counters["B_pairs"] = double(m.pairs) / n;
  state.counters["B_scratch"] = double(m.scratch) / n;
  state.counters["B_builder"] = double(m.builder) / n;
  state.counters["B_boundary"] = double(m.boundary) / n;
  state.counters["B_warm"] = double(m.warm) / n;
  state.counters["B_model"] = double(m.total()) / n;
  state.counters["boundary_samples"] = double(model.boundary().x.size());
}

// At `side`^3 particles (39: the scene's 59,319; 22: 10,648; 100: 1,000,000; 46 fills 45^3 =
// 91,125, the last layer falling just outside the block; the spacing is 0.975 m / side).
void matched(benchmark::State& state) {
  measureMatched(state, {"particle_spacing=" + std::to_string(0.975 / double(state.range(0)))});
}

// The same dam break at its own 0.025 m spacing with the block and the tank `percent`/100 times as
// wide in x and y (41: 8,775 particles; 130: 97,500; 410: 985,959): the same depth and viscosity
// number dt nu / h^2, so the viscosity CG needs the same iterations at every size and the cost per
// particle-step shows how the passes grow (matched/side refines h instead, and every solve's
// iterations grow with it). The pressure sweeps still grow with the block's width.
void wide(benchmark::State& state) {
  const double S = double(state.range(0)) / 100.0;
  auto triple = [](double a, double b, double c) { return "[" + std::to_string(a) + "," + std::to_string(b) + "," + std::to_string(c) + "]"; };
  measureMatched(state, {"emitters.0.max=" + triple(0.975 * S, 0.975 * S, 0.975),
                         "colliders.0.size=" + triple(4.0 * S, 1.5 * S, 3.0),
                         "colliders.0.center=" + triple(2.0 * S, 0.75 * S, 1.5)});
}

// The same over 20 sub-steps (0.1 s after the release frame): the first three hold the start-up
// of the hydrostatic pressure, whose iterations grow with the block's width, and weigh less here.
void wideLonger(benchmark::State& state) { wide(state); }

// One size per process run for a clean peak RSS (--benchmark_filter=matched/side:100/), 3 frames
// (sub-steps) each.
BENCHMARK(wide)
    ->ArgNames({"percent", "threads"})
    ->Args({41, 2})->Args({130, 2})->Args({410, 2})
    ->Unit(benchmark::kSecond)->Iterations(3)->UseRealTime();
BENCHMARK(wideLonger)
    ->ArgNames({"percent", "threads"})
    ->Args({130, 2})->Args({410, 2})
    ->Unit(benchmark::kSecond)->Iterations(20)->UseRealTime();
// The same over 20 sub-steps (0.1 s after the release frame), as wideLonger.
void matchedLonger(benchmark::State& state) { matched(state); }

BENCHMARK(matchedLonger)
    ->ArgNames({"side", "threads"})
    ->Args({46, 2})->Args({100, 2})
    ->Unit(benchmark::kSecond)->Iterations(20)->UseRealTime();
BENCHMARK(matched)
    ->ArgNames({"side", "threads"})
    ->Args({22, 2})->Args({39, 1})->Args({39, 2})->Args({46, 2})->Args({100, 2})
    ->Unit(benchmark::kSecond)->Iterations(3)->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
