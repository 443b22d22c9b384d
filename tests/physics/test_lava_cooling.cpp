// scenes/lava_cooling.json: a basalt flow on a slope slows and stops as it cools. Reports the front
// position, mean viscosity and solid fraction over time, and checks that solid particles are static.
#include <algorithm>
#include <cstdio>
#include <cstring>
#include <vector>

#include <gtest/gtest.h>

#include "core/parallel.h"
#include "sim/simulation.h"

namespace molten {
namespace {

struct Sample {
  double time, front, meanViscosity, solidFraction, meanTemperature;
};

double frontPosition(const ParticleSet<2>& p) {
  double front = -1e300;
  for (const Vec<2>& x : p.positions()) front = std::max(front, x[0]);
  return front;
}

TEST(LavaCooling, FrontSlowsAndStopsAsItCools) {
  auto scene = loadScene(MOLTEN_SOURCE_DIR "/scenes/lava_cooling.json");
  ASSERT_TRUE(scene.ok()) << scene.error().message;
  Simulation<2> sim(*scene);
  std::vector<Sample> samples;
  std::vector<Vec<2>> solidAt;  // positions of the solid particles one frame ago (by id)
  std::vector<std::uint32_t> solidIds;
  double maxSolidMotion = 0.0;
  for (int f = 0; f < scene->time.frames; ++f) {
    const FrameReport r = sim.advanceFrame();
    ASSERT_TRUE(r.finite) << "frame " << r.frame;
    const ParticleSet<2>& p = sim.particles();
    const ThermalReport& t = sim.thermalReport();
    samples.push_back({sim.time(), frontPosition(p), t.meanViscosity, t.solidFraction, t.meanTemperature});
    const auto state = p.attribute("state");
    for (std::size_t i = 0; i < p.size(); ++i) {
      const auto k = std::find(solidIds.begin(), solidIds.end(), p.ids()[i]);
      if (k != solidIds.end()) maxSolidMotion = std::max(maxSolidMotion, norm(p.positions()[i] - solidAt[k - solidIds.begin()]));
    }
    solidIds.clear();
    solidAt.clear();
    for (std::size_t i = 0; i < p.size(); ++i)
      if (state[i] >= 0.5f) {
        solidIds.push_back(p.ids()[i]);
        solidAt.push_back(p.positions()[i]);
      }
  }
  std::printf("   t (s)  front (m)  mean mu (Pa s)  solid fraction  mean T (K)\n");
  for (std::size_t k = 0; k < samples.size(); k += 12) {
    const Sample& s = samples[k];
    std::printf("%8.3f %10.4f %15.4g %15.4f %11.1f\n", s.time, s.front, s.meanViscosity, s.solidFraction,
                s.meanTemperature);
  }
  const Sample& last = samples.back();
  std::printf("%8.3f %10.4f %15.4g %15.4f %11.1f (last)\n", last.time, last.front, last.meanViscosity,
              last.solidFraction, last.meanTemperature);
  for (std::size_t k = 1; k < samples.size(); ++k)
    EXPECT_GE(samples[k].solidFraction, samples[k - 1].solidFraction) << "frame " << k + 1;
  EXPECT_EQ(maxSolidMotion, 0.0) << "solid particles moved";
  // Front speed over the first and the last fifth of the run.
  const std::size_t n = samples.size(), fifth = n / 5;
  const double early = (samples[fifth].front - samples[0].front) / (samples[fifth].time - samples[0].time);
  const double late = (samples[n - 1].front - samples[n - 1 - fifth].front) /
                      (samples[n - 1].time - samples[n - 1 - fifth].time);
  std::printf("front speed: first fifth %.4f m/s, last fifth %.4f m/s\n", early, late);
  EXPECT_GT(early, 0.1);           // it flowed
  EXPECT_LT(late, 0.02 * early);   // and stopped
  EXPECT_GT(last.solidFraction, 0.5);
  EXPECT_GT(last.meanViscosity, 100.0 * samples[0].meanViscosity);
}

// The thermal stage gathers per particle and sums in fixed blocks: the same bits at 1 and 2 threads.
std::uint64_t thermalHash(int threads) {
  const ThreadLimit limit(threads);
  auto scene = loadScene(MOLTEN_SOURCE_DIR "/scenes/lava_cooling.json");
  Simulation<2> sim(*scene);
  for (int f = 0; f < 24; ++f) (void)sim.advanceFrame();
  std::uint64_t hash = stateHash(sim.particles());
  for (const char* name : {"temperature", "melt_fraction", "state"})
    for (float v : sim.particles().attribute(name)) {
      std::uint32_t bits;
      std::memcpy(&bits, &v, sizeof bits);
      hash = (hash ^ bits) * 1099511628211ull;
    }
  return hash;
}

TEST(LavaCooling, DeterministicAcrossThreadCounts) { EXPECT_EQ(thermalHash(1), thermalHash(2)); }

}  // namespace
}  // namespace molten
