// The SPH model's walls follow the fluid (Akinci 2012 samples, sampled ahead of the flow): a gravity
// current that runs past the first sampling's reach gets the result of walls sampled whole.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <string>
#include <string_view>
#include <vector>

#include <nlohmann/json.hpp>

#include "core/byte_stream.h"
#include "scene/scene.h"
#include "sim/simulation.h"

#include "sph_fixtures.h"

namespace molten {
namespace {

struct Current {
  std::vector<Vec2> x;
  double front = 0.0;
  int regions = 0;  ///< how many sampled regions the walls went through
};

// A 2D gravity current (0.2 m block, rho 1000, mu 10 Pa s) on a no-slip floor against a no-slip wall,
// 0.8 s; the walls sampled 0.1 m ahead of the fluid (at least 2 (h + s) + 2 (h + s) = 0.12 m: the
// margin keeps twice the reach that boundaryCoversFluid checks), or in a given region.
Current runCurrent(bool given, double regionHi) {
  const double s = 0.01, rho = 1000.0;
  SphSettings st = test::sphSettings(s, rho, 10.0, 2.0);
  st.maxTimeStep = 0.005;
  st.viscosityTolerance = 1e-6;
  st.boundaryMargin = 0.1;
  if (given) {
    st.boundaryRegionSet = true;
    st.boundaryMin = {-0.1, -0.1};
    st.boundaryMax = {regionHi, 0.5};
  }
  SphModel<2> model(st);
  ParticleSet<2> p;
  test::fillBox<2>(p, Vec2{{0.0, 0.0}}, Vec2{{0.2, 0.2}}, s, rho);
  const std::vector<Collider<2>> walls = {test::plane<2>(Vec2{}, Vec2{{0.0, 1.0}}, 1.0),
                                          test::plane<2>(Vec2{}, Vec2{{1.0, 0.0}}, 1.0)};
  Current r;
  double lastHi = -1e300;
  for (int step = 0; step < 80; ++step) {
    const StepReport report = model.step(p, walls, Vec2{{0.0, -9.81}}, 0.01);
    EXPECT_TRUE(report.finite) << (report.failure ? report.failure : "non-finite");
    if (!report.finite) break;
    if (model.boundary().regionHi[0] != lastHi) ++r.regions;
    lastHi = model.boundary().regionHi[0];
  }
  r.x.assign(p.positions().begin(), p.positions().end());
  for (const Vec2& x : r.x) r.front = std::max(r.front, x[0]);
  return r;
}

TEST(SphWalls, WallsSampledAheadOfTheFlowGiveTheWholeWallsResult) {
  const Current ahead = runCurrent(false, 0.0), whole = runCurrent(true, 2.0), stale = runCurrent(true, 0.3);
  std::printf("gravity current at 0.8 s: front %.4f m with the walls sampled ahead (%d regions), %.4f m with "
              "them sampled whole, %.4f m with the walls of a region that ends at 0.3 m\n",
              ahead.front, ahead.regions, whole.front, stale.front);
  EXPECT_GE(ahead.regions, 3);
  EXPECT_GT(ahead.front, 0.3 + 0.1);  // the flow left the first sampling's reach
  ASSERT_EQ(ahead.x.size(), whole.x.size());
  EXPECT_EQ(std::memcmp(ahead.x.data(), whole.x.data(), ahead.x.size() * sizeof(Vec2)), 0)
      << "the walls sampled ahead differ from the walls sampled whole";
  // Without walls past 0.3 m the floor there is free-slip (only the collision projection holds the
  // fluid up): the front runs ahead, so the check above is not vacuous.
  EXPECT_GT(stale.front - whole.front, 2.0 * 0.01);
}


// A checkpoint keeps the sampled region and whether it grows; a state written before the region was
// kept (it ends after the depths) still loads, and its walls stay as they were sampled.
TEST(SphWalls, CheckpointsKeepTheSampledRegion) {
  const double s = 0.01, rho = 1000.0;
  SphSettings st = test::sphSettings(s, rho, 10.0, 2.0);
  SphModel<2> model(st);
  ParticleSet<2> p;
  test::fillBox<2>(p, Vec2{{0.0, 0.0}}, Vec2{{0.1, 0.1}}, s, rho);
  const std::vector<Collider<2>> walls = {test::plane<2>(Vec2{}, Vec2{{0.0, 1.0}}, 1.0)};
  ASSERT_TRUE(model.step(p, walls, Vec2{{0.0, -9.81}}, 0.005).finite);
  ByteWriter w;
  model.saveState(w);
  SphModel<2> resumed(st);
  ASSERT_TRUE(resumed.loadState(w.out, p, walls.size()));
  EXPECT_TRUE(resumed.boundary().regionGrows);
  EXPECT_EQ(resumed.boundary().regionLo, model.boundary().regionLo);
  EXPECT_EQ(resumed.boundary().regionHi, model.boundary().regionHi);
  EXPECT_EQ(resumed.boundary().x.size(), model.boundary().x.size());
  // After the region: the warm starts' ids (count, ids, next id), then the moving bodies'
  // sample frames (two empty arrays here).
  const std::size_t ids = sizeof(std::uint64_t) + p.size() * sizeof(std::uint32_t) + sizeof(std::uint32_t) +
                          2 * sizeof(std::uint64_t);
  const std::size_t region = 1 + 2 * sizeof(Vec2);  // the flag and the two corners
  SphModel<2> withoutIds(st);
  ASSERT_TRUE(withoutIds.loadState(std::string_view(w.out).substr(0, w.out.size() - ids), p, walls.size()));
  EXPECT_TRUE(withoutIds.boundary().regionGrows);
  SphModel<2> older(st);
  ASSERT_TRUE(older.loadState(std::string_view(w.out).substr(0, w.out.size() - ids - region), p, walls.size()));
  EXPECT_FALSE(older.boundary().regionGrows);
  EXPECT_EQ(older.boundary().x.size(), model.boundary().x.size());
  EXPECT_FALSE(older.loadState(std::string_view(w.out).substr(0, w.out.size() - 1), p, walls.size()));
}


// A moving body is sampled once, whole, and its samples move with it (rotation included): when the
// walls are sampled again for the fluid, the body keeps the samples it had, so the fluid beside it
// sees no jump in its wall (sampled afresh at a turned pose, the lattice cuts a box differently;
// in the Blender playback shot that burst lava out from under a paddle at 10 m/s).
TEST(SphWalls, AMovingBodyKeepsItsSamplesWhenTheWallsAreSampledAgain) {
  const double s = 0.04, rho = 1000.0, dt = 0.01;
  SphSettings st = test::sphSettings(s, rho, 1.0, 2.0);
  SphModel<3> model(st);
  ParticleSet<3> p;
  test::fillBox<3>(p, Vec3{{0.0, 0.0, 0.0}}, Vec3{{0.2, 0.2, 0.12}}, s, rho);
  std::vector<Collider<3>> colliders = {test::plane<3>(Vec3{}, Vec3{{0.0, 0.0, 1.0}}, 1.0)};
  Collider<3> paddle;
  paddle.shape = ColliderShape::Box;
  paddle.point = Vec3{{0.1, 0.1, 0.3}};
  paddle.halfExtents = Vec3{{0.13, 0.11, 0.09}};  // off the lattice
  paddle.motion.pivot = paddle.point;
  paddle.motion.keys = {ColliderKey{0.0, Vec3{}, Vec3{}}, ColliderKey{1.0, Vec3{{0.3, 0.0, 0.0}}, Vec3{{0.0, 0.0, 60.0}}}};
  paddle.advance(0.0);
  colliders.push_back(paddle);
  const Vec3 g{{0.0, 0.0, -9.81}};
  auto paddleSamples = [&] {
    std::vector<Vec3> local;
    const SphBoundary<3>& b = model.boundary();
    for (std::size_t k = 0; k < b.x.size(); ++k)
      if (b.collider[k] == 1) local.push_back(colliders[1].motion.localFromWorld(b.x[k]));
    return local;
  };
  colliders[1].advance(dt);
  ASSERT_TRUE(model.step(p, colliders, g, dt).finite);
  const std::vector<Vec3> first = paddleSamples();
  const std::size_t floorSamples = model.boundary().x.size() - first.size();
  ASSERT_GT(first.size(), 100u);
  for (int k = 0; k < 30; ++k) {
    for (Vec3& x : p.positions()) x[0] += 0.02;  // the fluid walks off the sampled floor
    colliders[1].advance(dt);
    ASSERT_TRUE(model.step(p, colliders, g, dt).finite);
  }
  EXPECT_GT(model.boundary().x.size() - first.size(), floorSamples) << "the floor was not sampled again";
  const std::vector<Vec3> last = paddleSamples();  // after 0.31 s: turned 18.6 degrees, moved 0.09 m
  ASSERT_EQ(last.size(), first.size());
  double drift = 0.0;
  for (std::size_t k = 0; k < first.size(); ++k) drift = std::max(drift, norm(last[k] - first[k]));
  EXPECT_LT(drift, 1e-9);  // put at the body's pose: no drift (moved by velocityAt: 1.1 mm here)
}

// A box driven into lava at 2 m/s (0.04 s steps, so each step holds several sub-steps): the lava
// ahead moves at about the box's speed and is not squeezed. The box's walls sit where the box is
// at each sub-step's end and the step size follows the box's speed; with the walls moved by v dt
// per sub-step (up to a step ahead of the box) and a step size from the fluid alone, the same
// push at 0.5 m/s threw particles out at 1.4 km/s, and at 1 m/s the viscosity solve diverged.
TEST(SphWalls, ABoxDrivenIntoLavaPushesItWithoutABurst) {
  const nlohmann::json scene = nlohmann::json::parse(R"({
    "name": "push", "dimension": 2, "time": {"fps": 25, "frames": 5, "substeps": 1},
    "gravity": [0, -9.81], "particle_spacing": 0.01, "density": 2700,
    "model": {"type": "sph", "viscosity": 1000, "max_time_step": 0.01},
    "emitters": [{"name": "block", "type": "box", "min": [0.0, 0.0], "max": [0.4, 0.1]}],
    "colliders": [
      {"name": "floor", "type": "plane", "point": [0, 0], "normal": [0, 1], "friction": 1},
      {"name": "paddle", "type": "box", "center": [-0.06, 0.1], "size": [0.1, 0.3], "velocity": [2.0, 0.0], "friction": 0.5}],
    "output": {"directory": "unused"}})");
  const Result<Scene> parsed = parseScene(scene, "push.json");
  ASSERT_TRUE(parsed.ok()) << parsed.error().message;
  Simulation<2> sim(parsed.value());
  double fastest = 0.0, squeezed = 0.0;
  for (int f = 0; f < 5; ++f) {
    const FrameReport r = sim.advanceFrame();
    ASSERT_TRUE(r.finite) << (r.failure ? r.failure : "");
    fastest = std::max(fastest, r.maxSpeed);
    squeezed = std::max(squeezed, r.maxDensityError);
  }
  double ahead = 0.0;  // the box's front is at 0.39 m after 0.2 s
  for (const Vec<2>& x : sim.particles().positions()) ahead = std::max(ahead, x[0]);
  std::printf("box at 2 m/s into lava: max speed %.2f m/s, worst compression %.1f %%, lava front %.3f m\n", fastest,
              100.0 * squeezed, ahead);
  EXPECT_LT(fastest, 1.5 * 2.0);
  EXPECT_LT(squeezed, 0.10);
  EXPECT_GT(ahead, 0.40);  // pushed on
}

/// The volcano shot (a vent on a DEM, SPH + thermal + yield) at s = 0.03 for `frames` frames,
/// with the scene's own walls region or, region = false, the walls following the lava. The x
/// extent of the lava at its first frame with particles and at the end.
struct Volcano {
  std::vector<Vec3> x;
  double firstLo = 0.0, firstHi = 0.0, lastLo = 0.0, lastHi = 0.0;
};

Volcano runVolcano(bool region, int frames) {
  const std::string file = std::string(MOLTEN_SOURCE_DIR) + "/scenes/volcano_lava_sph.json";
  std::ifstream in(file);
  nlohmann::json root = nlohmann::json::parse(in);
  root["particle_spacing"] = 0.03;
  if (!region) {
    root["model"].erase("boundary_min");
    root["model"].erase("boundary_max");
  }
  const Result<Scene> scene = parseScene(root, file);
  EXPECT_TRUE(scene.ok()) << scene.error().message;
  Volcano r;
  if (!scene.ok()) return r;
  Simulation<3> sim(scene.value());
  auto extent = [&](double& lo, double& hi) {
    lo = 1e300, hi = -1e300;
    for (const Vec3& p : sim.particles().positions()) lo = std::min(lo, p[0]), hi = std::max(hi, p[0]);
  };
  for (int f = 0; f < frames; ++f) {
    EXPECT_TRUE(sim.advanceFrame().finite);
    if (r.firstHi == 0.0 && sim.particles().size() > 0) extent(r.firstLo, r.firstHi);
  }
  extent(r.lastLo, r.lastHi);
  r.x.assign(sim.particles().positions().begin(), sim.particles().positions().end());
  return r;
}

// The same on the DEM: the walls start empty (the vent has not erupted) and grow with the flow, and
// the shot is the one with the scene's own region bit for bit. The flow leaves the first sampling's
// reach (the margin, 20 spacings = 0.6 m, less the 0.18 m that boundaryCoversFluid checks), so the
// walls were sampled again on the way.
TEST(SphWalls, TheVolcanoShotWithWallsFollowingTheLavaIsTheShotWithItsRegion) {
  const Volcano own = runVolcano(true, 60), ahead = runVolcano(false, 60);
  std::printf("volcano at s = 0.03, 60 frames: %zu particles; lava x %.3f..%.3f at its first frame, %.3f..%.3f at the "
              "end\n", ahead.x.size(), ahead.firstLo, ahead.firstHi, ahead.lastLo, ahead.lastHi);
  EXPECT_GT(ahead.x.size(), std::size_t(100));
  const double reach = 20.0 * 0.03 - 2.0 * (0.06 + 0.03);
  EXPECT_TRUE(ahead.lastHi > ahead.firstHi + reach || ahead.lastLo < ahead.firstLo - reach);
  ASSERT_EQ(own.x.size(), ahead.x.size());
  EXPECT_EQ(std::memcmp(own.x.data(), ahead.x.data(), own.x.size() * sizeof(Vec3)), 0);
}

}  // namespace
}  // namespace molten
