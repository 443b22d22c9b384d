// Every shipped model's result pinned to a constant (#16 item 6): a change that alters what a
// scene computes fails here and must say so (in its commit, with the new pins). The 1-vs-2-thread
// tests check determinism; these check that nothing moved. SPH runs its baseline (SSE2) pressure
// sweep so the pins hold on any x86-64 CPU; the AVX2 sweep is checked against it elsewhere.
#include <gtest/gtest.h>

#include <cstdio>
#include <string>
#include <vector>

#include "core/parallel.h"
#include "core/simd.h"
#include "sim/simulation.h"

namespace molten {
namespace {

struct Pin {
  const char* scene;
  std::vector<std::string> sets;
  int frames;
  std::uint64_t hash;
};

template <int D>
std::uint64_t hashOf(const Scene& scene, int frames) {
  Simulation<D> sim(scene);
  for (int f = 0; f < frames; ++f) EXPECT_TRUE(sim.advanceFrame().finite) << scene.file;
  return stateHash(sim.particles());
}

TEST(PinnedResults, EveryShippedModelReproducesItsStateHash) {
  ThreadLimit threads(2);
  simd::allowAvx2(false);
  const std::vector<Pin> pins = {
      {"goo_dam_break.json", {}, 10, 0x0966c9e7e54f3f85ull},  // Clavet
      {"lava_blob_incline.json", {}, 10, 0x29d2d0918349b865ull},  // Clavet with springs
      {"seed_lava.json", {}, 10, 0x6524fc5b00dd1e46ull},  // the seed field
      {"lava_cooling.json", {}, 10, 0xc72b863c46e1972full},  // Clavet + thermal, 2D
      {"lava_flow.json", {}, 20, 0x9706568547d1c6bdull},  // the main job
      {"lava_dam_break_sph.json", {"particle_spacing=0.06"}, 4, 0xfa8f00d8fca99ab2ull},  // SPH, 3D
      {"lava_release_2d.json", {}, 4, 0x0d7cd01ee9a6af1dull},  // SPH, 2D
      {"bingham_slump_2d.json", {}, 6, 0x2f5ef995c9c6061eull},  // SPH with a yield stress
      {"volcano_lava_sph.json", {"particle_spacing=0.03"}, 30, 0x3f32cb3b83f3c345ull},  // SPH + thermal + vent + DEM
  };
  for (const Pin& pin : pins) {
    auto scene = loadScene(std::string(MOLTEN_SOURCE_DIR) + "/scenes/" + pin.scene, pin.sets);
    ASSERT_TRUE(scene) << scene.error().message;
    const std::uint64_t h = scene->dimension == 2 ? hashOf<2>(scene.value(), pin.frames) : hashOf<3>(scene.value(), pin.frames);
    std::printf("  %-26s %3d frames: %016llx\n", pin.scene, pin.frames, (unsigned long long)h);
    EXPECT_EQ(h, pin.hash) << pin.scene << ": the result changed; if that is intended, say why in the commit and "
                                           "update this pin";
  }
  simd::allowAvx2(true);
}

}  // namespace
}  // namespace molten
