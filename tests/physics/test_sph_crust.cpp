// Solid lava in SPH (issue 15): frozen particles (state 1) are static walls of the molten ones.
//  - A molten layer resting on a frozen one: the frozen particles do not move at all, the molten
//    ones come to rest on them without a compression step at the contact, mass is kept.
//  - Freezing and melting again, both ways, at the model (a block frozen mid-slump stops dead,
//    thawed it flows on) and through the thermal stage (remelt on a hot floor).
//  - A cold floor grows a crust under a molten layer at the solidus: one-phase Stefan problem,
//    s = 2 lambda sqrt(kappa t), lambda e^(lambda^2) erf(lambda) = St / sqrt(pi),
//    St = c (Tm - Ts) / L (shared/docs/lava_physics.md §4; the same closed form as
//    tests/physics/test_thermal.cpp, here with the SPH flow on top of the crust).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <vector>

#include <nlohmann/json.hpp>

#include "core/attributes.h"
#include "sim/simulation.h"
#include "sph_fixtures.h"
#include "thermal_fixtures.h"

namespace molten {
namespace {

using testing::stefanLambda;

constexpr double kRho = 2600.0, kGravity = 9.81;

struct Layered {
  ParticleSet<2> p;
  std::vector<Collider<2>> walls;
  SphModel<2> model;
  double spacing;
  Layered(double s, int columns, int frozenRows, int moltenRows, double viscosity)
      : model(test::sphSettings(s, kRho, viscosity, 2.0)), spacing(s) {
    model.settings().maxTimeStep = 0.01;
    test::fillBox<2>(p, Vec<2>{0.0, 0.0}, Vec<2>{columns * s, (frozenRows + moltenRows) * s}, s, kRho);
    auto state = p.addAttribute(kState, 0.0f);
    for (std::size_t i = 0; i < p.size(); ++i) state[i] = p.positions()[i][1] < frozenRows * s ? 1.0f : 0.0f;
    walls.push_back(test::plane<2>(Vec<2>{0.0, 0.0}, Vec<2>{0.0, 1.0}, 1.0));
    walls.push_back(test::plane<2>(Vec<2>{0.0, 0.0}, Vec<2>{1.0, 0.0}, 0.0));
    walls.push_back(test::plane<2>(Vec<2>{columns * s, 0.0}, Vec<2>{-1.0, 0.0}, 0.0));
  }
  void run(double seconds, double dt = 0.01) {
    for (double t = 0.0; t < seconds - 0.5 * dt; t += dt) {
      const StepReport r = model.step(p, walls, Vec<2>{0.0, -kGravity}, dt);
      ASSERT_TRUE(r.finite) << (r.failure ? r.failure : "");
    }
  }
  bool frozen(std::size_t i) const { return p.attribute(kState)[i] >= 0.5f; }
};

double totalMass(const ParticleSet<2>& p) {
  double m = 0.0;
  for (double mi : p.masses()) m += mi;
  return m;
}

TEST(SphSolids, FrozenParticlesAreStaticWallsWithoutACompressionStep) {
  const double s = 0.01;
  const int columns = 30, frozenRows = 8, moltenRows = 16;
  Layered a(s, columns, frozenRows, moltenRows, 3000.0);
  const double mass = totalMass(a.p);
  std::vector<std::pair<std::uint32_t, Vec<2>>> start;
  for (std::size_t i = 0; i < a.p.size(); ++i)
    if (a.frozen(i)) start.push_back({a.p.ids()[i], a.p.positions()[i]});
  a.run(2.0);
  ASSERT_FALSE(::testing::Test::HasFatalFailure());
  // Frozen: exactly where they were (matched by id: the model moves them behind the molten ones).
  std::size_t frozen = 0;
  for (std::size_t i = 0; i < a.p.size(); ++i) {
    if (!a.frozen(i)) continue;
    ++frozen;
    const auto it = std::find_if(start.begin(), start.end(), [&](const auto& e) { return e.first == a.p.ids()[i]; });
    ASSERT_NE(it, start.end());
    EXPECT_EQ(a.p.positions()[i][0], it->second[0]);
    EXPECT_EQ(a.p.positions()[i][1], it->second[1]);
    EXPECT_EQ(norm(a.p.velocities()[i]), 0.0);
  }
  EXPECT_EQ(frozen, start.size());
  EXPECT_EQ(a.p.size(), std::size_t(columns * (frozenRows + moltenRows)));
  EXPECT_DOUBLE_EQ(totalMass(a.p), mass);
  // Molten: at rest on the crust, nowhere inside it, and no denser at the contact than elsewhere.
  const auto rho = a.p.attribute(kDensity);
  double contact = 0.0, bulk = 0.0, lowest = 1e9, fastest = 0.0;
  int nContact = 0, nBulk = 0;
  for (std::size_t i = 0; i < a.p.size(); ++i) {
    if (a.frozen(i)) continue;
    const double y = a.p.positions()[i][1] / s - frozenRows;  // spacings above the crust
    lowest = std::min(lowest, y);
    fastest = std::max(fastest, norm(a.p.velocities()[i]));
    const double e = rho[i] / kRho - 1.0;
    if (y < 1.0) { contact = std::max(contact, e); ++nContact; }
    else if (y > 2.0 && y < moltenRows - 3.0) { bulk = std::max(bulk, e); ++nBulk; }
  }
  std::printf("molten on frozen: lowest molten %.3f spacings above the crust, max speed %.2e m/s, "
              "max compression %.3f %% at the contact (%d), %.3f %% in the bulk (%d)\n",
              lowest, fastest, 100.0 * contact, nContact, 100.0 * bulk, nBulk);
  EXPECT_EQ(nContact, columns);
  EXPECT_GT(lowest, 0.3);           // the first molten row sat at 0.5 spacings: it did not sink
  EXPECT_LT(fastest, 1e-3);         // at rest
  EXPECT_LT(contact, 0.01);         // compression below 1 % at the molten-solid contact
  EXPECT_LT(contact, bulk + 0.005); // and not above the hydrostatic bulk by more than half a per cent
}

// A body that runs into the crust shoves it ahead: a frozen row that a moving box sweeps into ends
// on the box's face, never inside it (left there, it would wall the fluid in over the box's own
// samples), while a frozen row out of its path stays where it froze.
TEST(SphSolids, AMovingBodyShovesTheCrustAhead) {
  const double s = 0.01;
  Layered a(s, 30, 2, 6, 3000.0);
  Collider<2> box;
  box.shape = ColliderShape::Box;
  box.point = Vec<2>{-0.05, 0.05};
  box.halfExtents = Vec<2>{0.04, 0.1};  // from y = -0.05 (below the floor) to 0.15: through the crust
  box.velocity = Vec<2>{0.5, 0.0};
  a.walls.push_back(box);
  a.walls.erase(a.walls.begin() + 1);  // no wall at x = 0: the box comes in from the left
  const std::size_t frozenBefore = std::count_if(a.p.attribute(kState).begin(), a.p.attribute(kState).end(),
                                                 [](float v) { return v >= 0.5f; });
  for (int k = 0; k < 20; ++k) {  // 0.2 s: the box's front from x = -0.01 to 0.09
    for (Collider<2>& c : a.walls) c.advance(0.01);
    ASSERT_TRUE(a.model.step(a.p, a.walls, Vec<2>{0.0, -kGravity}, 0.01).finite);
  }
  const Collider<2>& moved = a.walls.back();
  double deepest = 0.0, farthest = 0.0;
  std::size_t frozen = 0;
  for (std::size_t i = 0; i < a.p.size(); ++i) {
    if (!a.frozen(i)) continue;
    ++frozen;
    deepest = std::min(deepest, moved.distance(a.p.positions()[i]));
    farthest = std::max(farthest, a.p.positions()[i][0]);
  }
  std::printf("frozen particles after the box's sweep: deepest %.4f m inside it, farthest at x = %.3f m\n", -deepest, farthest);
  EXPECT_EQ(frozen, frozenBefore);
  EXPECT_GE(deepest, -0.5 * s - 1e-12);  // at most the projection's tolerance inside (left in place: 0.035 m)
  EXPECT_NEAR(farthest, 0.295, 1e-9);    // the row's far end did not move
}

// A block slumping on a floor: frozen it stops dead, thawed it flows on.
TEST(SphSolids, FreezingStopsAFlowAndThawingReleasesIt) {
  const double s = 0.01;
  Layered a(s, 10, 0, 20, 10.0);
  a.walls.resize(1);  // floor only: the block slumps both ways
  auto front = [&] {
    double x = 0.0;
    for (const Vec<2>& xi : a.p.positions()) x = std::max(x, xi[0]);
    return x;
  };
  const double x0 = front();
  a.run(0.3);
  const double x1 = front();
  EXPECT_GT(x1 - x0, 2.0 * s);  // it slumps
  for (float& st : a.p.attribute(kState)) st = 1.0f;
  const std::vector<Vec<2>> held(a.p.positions().begin(), a.p.positions().end());
  a.run(0.3);
  for (std::size_t i = 0; i < held.size(); ++i) {  // all frozen: nothing is reordered or moved
    EXPECT_EQ(a.p.positions()[i][0], held[i][0]);
    EXPECT_EQ(a.p.positions()[i][1], held[i][1]);
  }
  for (float& st : a.p.attribute(kState)) st = 0.0f;
  a.run(0.3);
  const double x2 = front();
  std::printf("slump front: %.4f m, after 0.3 s %.4f m, frozen 0.3 s, thawed 0.3 s %.4f m\n", x0, x1, x2);
  EXPECT_GT(x2 - x1, 1.0 * s);  // it flows again
}


constexpr double kHeat = 1150.0, kConductivity = 1.5, kSolidus = 1253.0, kFloor = 300.0;

/// A 2D SPH layer (columns x rows spacings) at the solidus between insulated free-slip walls on a
/// no-slip floor held at kFloor; radiation and convection off. The thermal step is 0.05 s^2/kappa.
nlohmann::json crustScene(double s, int columns, int rows, double latent, int frames, bool remelt, double floorT,
                          double blockT) {
  const double kappa = kConductivity / (kRho * kHeat), dt = 1.0 / (24.0 * 8.0);
  const double timeScale = 0.05 * s * s / kappa / dt;
  const double W = columns * s, H = rows * s;
  return {
      {"name", "sph_crust"}, {"dimension", 2},
      {"time", {{"fps", 24}, {"frames", frames}, {"substeps", 8}}},
      {"gravity", {0.0, -kGravity}}, {"particle_spacing", s},
      {"model", {{"type", "sph"}, {"max_time_step", 0.01}}},
      {"thermal",
       {{"material",
         {{"density", kRho}, {"heat_capacity", kHeat}, {"conductivity", kConductivity},
          {"eruption_temperature", kSolidus + 100.0}, {"solidus_temperature", kSolidus},
          {"latent_heat", latent}, {"viscosity_law", "arrhenius"}, {"reference_viscosity", 1e4},
          {"arrhenius_slope", 0.0}}},
        {"radiation", false}, {"convection", 0.0}, {"time_scale", timeScale}, {"remelt", remelt}}},
      {"emitters", {{{"name", "layer"}, {"type", "box"}, {"min", {0.0, 0.0}}, {"max", {W, H}},
                     {"temperature", blockT}}}},
      {"colliders",
       {{{"name", "floor"}, {"type", "plane"}, {"point", {0.0, 0.0}}, {"normal", {0.0, 1.0}}, {"friction", 1.0},
         {"temperature", floorT}},
        {{"name", "left"}, {"type", "plane"}, {"point", {0.0, 0.0}}, {"normal", {1.0, 0.0}}, {"friction", 0.0}},
        {{"name", "right"}, {"type", "plane"}, {"point", {W, 0.0}}, {"normal", {-1.0, 0.0}}, {"friction", 0.0}}}},
      {"output", {{"directory", "out/sph_crust"}}}};
}

TEST(SphCrust, ColdFloorGrowsTheStefanCrust) {
  const double s = 0.01, St = 1.0, latent = kHeat * (kSolidus - kFloor) / St;
  const int columns = 16, rows = 30;
  const double kappa = kConductivity / (kRho * kHeat), lambda = stefanLambda(St);
  auto scene = parseScene(crustScene(s, columns, rows, latent, 1, false, kFloor, kSolidus), "sph_crust.json");
  ASSERT_TRUE(scene) << scene.error().message;
  const double timeScale = scene->thermal->timeScale;
  Simulation<2> sim(scene.value());
  const double mass = rows * columns * kRho * s * s;
  double lastSolid = 0.0;
  for (double target : {6.0, 9.0, 12.0}) {  // crust thickness in spacings
    const double t = std::pow(target * s / (2.0 * lambda), 2.0) / kappa;
    while (sim.time() * timeScale < t - 1e-9) {
      const FrameReport f = sim.advanceFrame();
      ASSERT_TRUE(f.finite) << (f.failure ? f.failure : "");
    }
    const auto& p = sim.particles();
    const auto melt = p.attribute(kMeltFraction);
    const auto state = p.attribute(kState);
    // Solid content per column (latent heat released), and the frozen particles' height.
    double solid = 0.0, frozenTop = 0.0, fastest = 0.0, m = 0.0;
    std::size_t frozen = 0;
    for (std::size_t i = 0; i < p.size(); ++i) {
      solid += (1.0 - melt[i]) * s / columns;
      m += p.masses()[i];
      if (state[i] >= 0.5f) {
        ++frozen;
        frozenTop = std::max(frozenTop, p.positions()[i][1]);
      } else {
        fastest = std::max(fastest, norm(p.velocities()[i]));
      }
    }
    const double exact = 2.0 * lambda * std::sqrt(kappa * sim.time() * timeScale);
    std::printf("SPH crust t = %.0f s: solid %.4f m, frozen %zu particles (%.1f rows, top %.4f m), Stefan %.4f m "
                "(%+.2f %%), molten max speed %.1e m/s\n", sim.time() * timeScale, solid, frozen,
                double(frozen) / columns, frozenTop, exact, 100.0 * (solid / exact - 1.0), fastest);
    EXPECT_LT(std::abs(solid / exact - 1.0), 0.10) << "t = " << t;
    EXPECT_LT(std::abs(double(frozen) / columns * s / exact - 1.0), 0.10) << "frozen rows";
    EXPECT_GE(solid, lastSolid);
    EXPECT_LT(fastest, 1e-3);             // the molten layer rests on its crust
    EXPECT_NEAR(m, mass, 1e-9 * mass);    // nothing lost
    EXPECT_EQ(p.size(), std::size_t(rows * columns));
    lastSolid = solid;
  }
}

// Remelt, through the thermal stage: a frozen layer on a floor above the solidus melts from the
// floor up when remelt is on, and stays frozen when it is off.
TEST(SphCrust, RemeltOnAHotFloorThawsTheLayerFromBelow) {
  const double s = 0.01;
  for (bool remelt : {false, true}) {
    auto scene = parseScene(crustScene(s, 12, 12, 3.5e5, 48, remelt, kSolidus + 200.0, kSolidus - 20.0),
                            "sph_crust.json");
    ASSERT_TRUE(scene) << scene.error().message;
    Simulation<2> sim(scene.value());
    for (int f = 0; f < 48; ++f) ASSERT_TRUE(sim.advanceFrame().finite) << "frame " << f;
    const auto& p = sim.particles();
    const std::size_t molten = moltenCount(p);
    double lowestFrozen = 1e9, highestMolten = 0.0;
    for (std::size_t i = 0; i < p.size(); ++i)
      (p.attribute(kState)[i] >= 0.5f ? lowestFrozen : highestMolten) =
          p.attribute(kState)[i] >= 0.5f ? std::min(lowestFrozen, p.positions()[i][1])
                                         : std::max(highestMolten, p.positions()[i][1]);
    std::printf("remelt %s: %zu of %zu molten, highest molten %.3f m, lowest frozen %.3f m\n", remelt ? "on" : "off",
                molten, p.size(), highestMolten, lowestFrozen);
    if (!remelt) {
      EXPECT_EQ(molten, 0u);  // emitted below the solidus, frozen, and it stays so
    } else {
      EXPECT_GE(molten, 2u * 12u);              // at least the two rows next to the floor
      EXPECT_LT(molten, p.size());              // from below: the top has not melted yet
      EXPECT_LT(highestMolten, lowestFrozen + s);  // melted from the floor up
    }
  }
}

}  // namespace
}  // namespace molten
