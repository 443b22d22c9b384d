// SPH scenes in SI units through the scene layer: density error of the 3D lava dam break
// (mu = 1e4 Pa s, rho = 2700 kg/m^3), and the 2D and 3D viscous releases read back from their PLY
// caches (directly and through the probe, pipeline/probe.h); bit-identical results at 1 and 2 threads
// (the coloured Gauss-Seidel pressure sweeps and the deterministic reductions).
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>

#include "io/ply.h"
#include "pipeline/probe.h"
#include "pipeline/run.h"
#include "core/parallel.h"
#include "core/simd.h"
#include "sim/simulation.h"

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

template <int D>
std::uint64_t hashAfterFrames(const std::string& file, std::vector<std::string> sets, int frames, int threads) {
  ThreadLimit limit(threads);
  auto scene = loadScene(kScenes + file, sets);
  EXPECT_TRUE(scene) << scene.error().message;
  if (!scene) return 0;
  Simulation<D> sim(scene.value());
  for (int f = 0; f < frames; ++f) EXPECT_TRUE(sim.advanceFrame().finite);
  return stateHash(sim.particles());
}

TEST(SphScenes, SameStateAtOneAndTwoThreads) {
  const std::vector<std::string> dam = {"particle_spacing=0.05"};
  const std::uint64_t one3 = hashAfterFrames<3>("lava_dam_break_sph.json", dam, 6, 1);
  const std::uint64_t two3 = hashAfterFrames<3>("lava_dam_break_sph.json", dam, 6, 2);
  const std::uint64_t one2 = hashAfterFrames<2>("lava_release_2d.json", {}, 4, 1);
  const std::uint64_t two2 = hashAfterFrames<2>("lava_release_2d.json", {}, 4, 2);
  std::printf("3D dam break: %016llx (1 thread) %016llx (2); 2D release: %016llx %016llx\n",
              (unsigned long long)one3, (unsigned long long)two3, (unsigned long long)one2, (unsigned long long)two2);
  EXPECT_EQ(one3, two3);
  EXPECT_EQ(one2, two2);
}

// The AVX2 + FMA kernels (core/simd.h: the Gauss-Seidel sweep, the viscosity assembly and CG product) against
// the baseline SSE2 ones: the same solves up to rounding (FMA, the order of the pair sums). Over 4 frames of the 3D dam break the positions
// differ by 1e-15 to 3e-13 m; the bound, 1e-9 m (2e-8 spacings), leaves room for rounding only.
TEST(SphScenes, Avx2KernelsMatchTheBaseline) {
  if (!simd::avx2()) GTEST_SKIP() << "this CPU has no AVX2 + FMA: only the baseline kernels exist here";
  std::vector<Vec3> first;  // after frame 1 (the emitter fills the block in the first frame)
  auto run = [&first](bool avx2) {
    simd::allowAvx2(avx2);
    auto scene = loadScene(kScenes + "lava_dam_break_sph.json", {"particle_spacing=0.05"});
    EXPECT_TRUE(scene) << scene.error().message;
    Simulation<3> sim(scene.value());
    for (int f = 0; f < 4; ++f) {
      EXPECT_TRUE(sim.advanceFrame().finite);
      if (f == 0) first.assign(sim.particles().positions().begin(), sim.particles().positions().end());
    }
    simd::allowAvx2(true);
    return std::vector<Vec3>(sim.particles().positions().begin(), sim.particles().positions().end());
  };
  const auto wide = run(true), base = run(false);
  ASSERT_EQ(wide.size(), base.size());
  ASSERT_EQ(first.size(), base.size());
  double worst = 0.0, moved = 0.0;
  for (std::size_t i = 0; i < wide.size(); ++i) {
    worst = std::max(worst, norm(wide[i] - base[i]));
    moved = std::max(moved, norm(base[i] - first[i]));
  }
  std::printf("AVX2 against SSE2 kernels after 4 frames: max |dx| %.2e m (frames 2-4 moved particles up to %.3f m)\n",
              worst, moved);
  EXPECT_GT(moved, 0.01);             // the lava moved
  EXPECT_LT(worst, 1e-9);
}

TEST(SphScenes, ReleaseFrontIsReadableFromTheCache) {
  auto scene = loadScene(kScenes + "lava_release_2d.json", {"time.frames=6"});
  ASSERT_TRUE(scene) << scene.error().message;
  const std::string dir = (std::filesystem::temp_directory_path() / "molten_sph_release").string();
  RunOptions options;
  options.outputDirectory = dir;
  options.overwrite = true;  // the cache of an earlier test run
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

/// Runs a release scene into a temporary cache and probes it.
Result<ProbeResult> probedRelease(const std::string& file, const std::vector<std::string>& sets, ProbeOptions probe) {
  auto scene = loadScene(kScenes + file, sets);
  if (!scene) return scene.error();
  RunOptions options;
  options.outputDirectory = (std::filesystem::temp_directory_path() / ("molten_probe_" + file)).string();
  options.overwrite = true;  // the cache of an earlier test run
  auto summary = runScene(scene.value(), options, {});
  if (!summary) return summary.error();
  if (summary->status != "complete") return Error{summary->message};
  probe.cache = *options.outputDirectory;
  return probeCache(probe);
}

/// The front starts at the fill's edge (within one spacing) and never moves back.
void expectMonotoneFrontFrom(const ProbeResult& r, double edge, double spacing, const char* what) {
  ASSERT_FALSE(r.rows.empty());
  EXPECT_NEAR(r.rows.front().front, edge, spacing) << what;
  for (std::size_t k = 0; k < r.rows.size(); ++k) {
    std::printf("%s frame %d t %.2f s: front %.5f m\n", what, r.rows[k].frame, r.rows[k].time, r.rows[k].front);
    if (k > 0) {
      EXPECT_GE(r.rows[k].front, r.rows[k - 1].front) << what << " frame " << r.rows[k].frame;
    }
  }
}

TEST(SphScenes, ProbedFrontOfThe2DReleaseStartsAtTheBlockFaceAndAdvances) {
  // 20 fps: frame 1 is 0.05 s after the release, before the face has moved a spacing.
  auto r = probedRelease("lava_release_2d.json", {"time.frames=8", "time.fps=20"}, ProbeOptions{});
  ASSERT_TRUE(r) << r.error().message;
  expectMonotoneFrontFrom(r.value(), 0.2, 0.01, "2D release");
  EXPECT_GT(r->rows.back().front, 0.2 + 0.01);
}

TEST(SphScenes, ProbedRadialFrontOfThe3DReleaseStartsAtTheCylinderRimAndAdvances) {
  ProbeOptions probe;
  probe.radial = true;
  auto r = probedRelease("lava_release_3d.json", {"time.frames=8", "time.fps=20"}, probe);
  ASSERT_TRUE(r) << r.error().message;
  EXPECT_NEAR(r->center[0], 0.0, 1e-3);  // the lattice is symmetric about the axis
  EXPECT_NEAR(r->center[1], 0.0, 1e-3);
  expectMonotoneFrontFrom(r.value(), 0.1, 0.01, "3D release");
  EXPECT_GT(r->rows.back().front, 0.1 + 0.005);
}

}  // namespace
}  // namespace molten
