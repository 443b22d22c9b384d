// scenes/seed_lava.json under the seed field: the report's Figure 1 claim, "the darker particles
// represent older particles and lower speed", as numbers.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <string>

#include "core/parallel.h"
#include "scene/scene.h"
#include "sim/simulation.h"

namespace molten {
namespace {

const std::string kLava = std::string(MOLTEN_SOURCE_DIR) + "/scenes/seed_lava.json";

struct AgeSplit {
  double oldSpeed = 0.0, youngSpeed = 0.0;  // mean |v|, m/s
  std::size_t old = 0, young = 0;
};

/// Runs the scene for its frames (or `frames`) and splits the particles at the age threshold.
AgeSplit runLava(const std::vector<std::string>& overrides, int frames = 0) {
  const Result<Scene> scene = loadScene(kLava, overrides);
  EXPECT_TRUE(scene.ok()) << scene.error().message;
  if (!scene.ok()) return {};
  Simulation<3> sim(scene.value());
  const int total = frames > 0 ? frames : scene->time.frames;
  for (int f = 0; f < total; ++f) EXPECT_TRUE(sim.advanceFrame().finite) << "frame " << f;
  const SeedFieldSettings& s = std::get<SeedFieldSettings>(scene->model);
  AgeSplit split;
  const auto v = sim.particles().velocities();
  const auto age = sim.particles().ages();
  for (std::size_t i = 0; i < v.size(); ++i) {
    const bool isOld = age[i] * s.fps > s.ageThreshold;
    (isOld ? split.oldSpeed : split.youngSpeed) += norm(v[i]);
    ++(isOld ? split.old : split.young);
  }
  if (split.old) split.oldSpeed /= double(split.old);
  if (split.young) split.youngSpeed /= double(split.young);
  return split;
}

TEST(SeedLava, OlderParticlesAreSlower) {
  const AgeSplit s = runLava({});
  std::printf("seed_lava frame 120: %zu old particles (> 50 frames) mean speed %.4f m/s, "
              "%zu young mean speed %.4f m/s\n", s.old, s.oldSpeed, s.young, s.youngSpeed);
  ASSERT_GT(s.old, 500u);
  ASSERT_GT(s.young, 500u);
  EXPECT_LT(s.oldSpeed, 0.5 * s.youngSpeed);
}

TEST(SeedLava, CoolingSlowsTheOldFlow) {
  // Mid-run, before the old lava has reached the floor: cooling drag and thickening, not the
  // colliders, make the difference for the particles past the threshold.
  const AgeSplit cooled = runLava({}, 60);
  const AgeSplit hot = runLava({"model.cooling=0", "model.thickening=0"}, 60);
  std::printf("seed_lava frame 60, old particles: mean speed %.4f m/s cooled, %.4f m/s without cooling\n",
              cooled.oldSpeed, hot.oldSpeed);
  ASSERT_GT(cooled.old, 100u);
  EXPECT_LT(cooled.oldSpeed, 0.85 * hot.oldSpeed);
}

TEST(SeedLava, DeterministicAcrossThreadCounts) {
  const Result<Scene> scene = loadScene(kLava);
  ASSERT_TRUE(scene.ok()) << scene.error().message;
  const auto hashAfter = [&](int threads) {
    ThreadLimit limit(threads);
    Simulation<3> sim(scene.value());
    for (int f = 0; f < 36; ++f) sim.advanceFrame();
    return stateHash(sim.particles());
  };
  EXPECT_EQ(hashAfter(1), hashAfter(0));
}

}  // namespace
}  // namespace molten
