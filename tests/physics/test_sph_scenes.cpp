// SPH scenes in SI units through the scene layer: density error of the 3D lava dam break
// (mu = 1e4 Pa s, rho = 2700 kg/m^3), and the 2D viscous release read back from its PLY cache.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>

#include "io/ply.h"
#include "pipeline/run.h"
#include "scene/simulation.h"

namespace molten {
namespace {

const std::string kScenes = std::string(MOLTEN_SOURCE_DIR) + "/scenes/";

TEST(SphScenes, LavaDamBreakDensityErrorBelowOnePercent) {
  auto scene = loadScene(kScenes + "lava_dam_break_sph.json", {"particle_spacing=0.05"});
  ASSERT_TRUE(scene) << scene.error().message;
  Simulation<3> sim(scene.value());
  double worstMax = 0.0, worstMean = 0.0, front = 0.0;
  for (int f = 0; f < 12; ++f) {  // 0.5 s: the collapse and the start of the spreading
    const FrameReport r = sim.advanceFrame();
    ASSERT_TRUE(r.finite) << (r.failure ? r.failure : "non-finite");
    worstMax = std::max(worstMax, r.maxDensityError);
    worstMean = std::max(worstMean, r.meanDensityError);
  }
  for (const Vec3& x : sim.particles().positions()) front = std::max(front, x[0]);
  std::printf("dam break (%zu particles, 0.5 s): density error max %.3f %%, mean %.4f %%; front %.3f m\n",
              sim.particles().size(), 100.0 * worstMax, 100.0 * worstMean, front);
  EXPECT_LT(worstMax, 0.01);
  EXPECT_LT(worstMean, 0.01);
  EXPECT_GT(front, 0.575 + 0.02);  // the front row started at 0.575 m: the lava moved out
}

TEST(SphScenes, ReleaseFrontIsReadableFromTheCache) {
  auto scene = loadScene(kScenes + "lava_release_2d.json", {"time.frames=6"});
  ASSERT_TRUE(scene) << scene.error().message;
  const std::string dir = (std::filesystem::temp_directory_path() / "molten_sph_release").string();
  RunOptions options;
  options.outputDirectory = dir;
  auto summary = runScene(scene.value(), options, {});
  ASSERT_TRUE(summary) << summary.error().message;
  ASSERT_EQ(summary->status, "complete");
  double previous = 0.2;  // the block's initial face
  for (int f = 1; f <= 6; ++f) {
    auto frame = readPly(dir + "/" + frameFileName(f));
    ASSERT_TRUE(frame) << frame.error().message;
    const PlyColumn* x = frame->column("x");
    ASSERT_NE(x, nullptr);
    const double front = *std::max_element(x->values.begin(), x->values.end());
    std::printf("frame %d: front %.4f m\n", f, front);
    EXPECT_GE(front, previous - 0.005);  // the front never retreats (by more than a spacing/2)
    previous = std::max(previous, front);
  }
  EXPECT_GT(previous, 0.2 + 0.01);
}

}  // namespace
}  // namespace molten
