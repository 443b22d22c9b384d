// ParticleSet's optional previous positions: a set that keeps none holds none through adds,
// reorders and removals; turned on, they start at the positions. Simulation keeps them for the
// prediction-relaxation models only, and checkpoints carry them where they are kept.
#include <gtest/gtest.h>

#include "scene/scene.h"
#include "sim/simulation.h"

namespace molten {
namespace {

ParticleSet<3> row(int n) {
  ParticleSet<3> p;
  for (int k = 0; k < n; ++k) p.add(Vec<3>{double(k), 0.0, 0.0}, Vec<3>{}, 1.0);
  return p;
}

TEST(ParticleSet, WithoutPreviousPositionsAddsReordersAndRemovesTheRest) {
  ParticleSet<3> p;
  p.keepPreviousPositions(false);
  for (int k = 0; k < 5; ++k) p.add(Vec<3>{double(k), 0.0, 0.0}, Vec<3>{}, double(k + 1));
  EXPECT_TRUE(p.previousPositions().empty());
  const std::uint32_t order[] = {4, 2, 0, 1, 3};
  p.permute(order);
  EXPECT_TRUE(p.previousPositions().empty());
  EXPECT_EQ(p.positions()[0][0], 4.0);
  EXPECT_EQ(p.masses()[1], 3.0);
  const std::uint8_t remove[] = {0, 1, 0, 0, 0};
  p.removeIf(remove);
  ASSERT_EQ(p.size(), 4u);
  EXPECT_TRUE(p.previousPositions().empty());
  EXPECT_EQ(p.positions()[1][0], 0.0);
  p.keepPreviousPositions(true);
  ASSERT_EQ(p.previousPositions().size(), 4u);
  for (std::size_t i = 0; i < p.size(); ++i) EXPECT_EQ(p.previousPositions()[i][0], p.positions()[i][0]);
}

TEST(ParticleSet, KeepsPreviousPositionsByDefault) {
  ParticleSet<3> p = row(3);
  ASSERT_EQ(p.previousPositions().size(), 3u);
  p.keepPreviousPositions(false);
  EXPECT_TRUE(p.previousPositions().empty());
  p.add(Vec<3>{}, Vec<3>{}, 1.0);
  EXPECT_TRUE(p.previousPositions().empty());
}

TEST(ParticleSet, SimulationKeepsPreviousPositionsForClavetOnlyAndCheckpointsCarryThem) {
  for (const auto& [file, keeps] : {std::pair{"lava_dam_break_sph.json", false}, std::pair{"goo_dam_break.json", true}}) {
    auto scene = loadScene(std::string(MOLTEN_SOURCE_DIR) + "/scenes/" + file, {"particle_spacing=0.1"});
    ASSERT_TRUE(scene.ok()) << scene.error().message;
    Simulation<3> sim(scene.value());
    sim.advanceFrame();
    ASSERT_GT(sim.particles().size(), 0u) << file;
    EXPECT_EQ(sim.particles().previousPositions().size(), keeps ? sim.particles().size() : 0u) << file;
    Simulation<3> back(scene.value());
    ASSERT_TRUE(back.loadCheckpoint(sim.saveCheckpoint(), file).ok()) << file;
    EXPECT_EQ(back.particles().previousPositions().size(), keeps ? sim.particles().size() : 0u) << file;
    if (keeps) {
      for (std::size_t i = 0; i < sim.particles().size(); ++i)
        EXPECT_EQ(back.particles().previousPositions()[i], sim.particles().previousPositions()[i]) << i;
    }
  }
}

}  // namespace
}  // namespace molten
