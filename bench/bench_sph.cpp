// SPH throughput on the 3D lava dam break (scenes/lava_dam_break_sph.json: mu = 1e4 Pa s,
// rho = 2700 kg/m^3). One benchmark iteration = one frame (1/24 s simulated, CFL sub-steps inside).
// Counters: wall seconds per simulated second, particle sub-steps per second, iterations per sub-step.
// Run: build/bench/bench_sph --benchmark_filter=... (spacing 0.02 m: 48k particles).
#include <benchmark/benchmark.h>

#include <string>

#include "scene/simulation.h"

namespace {

void damBreak(benchmark::State& state, double spacing) {
  auto scene = molten::loadScene(std::string(MOLTEN_SOURCE_DIR) + "/scenes/lava_dam_break_sph.json",
                                 {"particle_spacing=" + std::to_string(spacing)});
  if (!scene) {
    state.SkipWithError(scene.error().message.c_str());
    return;
  }
  molten::Simulation<3> sim(scene.value());
  sim.advanceFrame();  // the release: boundary sampling and the first, stiffest steps
  double simulated = 0.0;
  long subSteps = 0, pressure = 0, viscosity = 0;
  for (auto _ : state) {
    const double t0 = sim.time();
    const molten::FrameReport r = sim.advanceFrame();
    if (!r.finite) {
      state.SkipWithError(r.failure ? r.failure : "non-finite");
      return;
    }
    simulated += sim.time() - t0;
    subSteps += r.subSteps;
    pressure += r.pressureIterations;
    viscosity += r.viscosityIterations;
  }
  const double n = double(sim.particles().size());
  state.counters["particles"] = n;
  state.counters["sub_steps_per_frame"] = double(subSteps) / double(state.iterations());
  state.counters["pressure_its_per_sub_step"] = double(pressure) / double(subSteps);
  state.counters["viscosity_its_per_sub_step"] = double(viscosity) / double(subSteps);
  state.counters["simulated_s"] = simulated;
  state.counters["wall_s_per_simulated_s"] =
      benchmark::Counter(simulated, benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
  state.counters["particle_sub_steps_per_s"] = benchmark::Counter(n * double(subSteps), benchmark::Counter::kIsRate);
}

BENCHMARK_CAPTURE(damBreak, spacing_0_04_6k, 0.04)->Unit(benchmark::kSecond)->Iterations(4)->UseRealTime();
BENCHMARK_CAPTURE(damBreak, spacing_0_02_48k, 0.02)->Unit(benchmark::kSecond)->Iterations(2)->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
