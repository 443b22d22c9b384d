// The thermal stage's hooks into the models: per-particle Clavet coefficients from curves (pair
// averages), solid particles as infinite mass, and the seed's age-driven freezing.
#include <gtest/gtest.h>

#include "material/thermal_stage.h"
#include "models/clavet.h"

namespace molten {
namespace {

ParticleSet<2> approachingPair() {
  ParticleSet<2> p;
  p.add(Vec<2>{0.0, 0.0}, Vec<2>{1.0, 0.0}, 1.0);
  p.add(Vec<2>{0.05, 0.0}, Vec<2>{-1.0, 0.0}, 1.0);
  return p;
}

TEST(ThermalCoupling, UniformCoefficientAttributeEqualsTheSetting) {
  ClavetSettings s;
  s.radius = 0.1;
  s.linearViscosity = 3.0;
  s.quadraticViscosity = 0.5;
  ParticleSet<2> plain = approachingPair(), curved = approachingPair();
  curved.addAttribute("clavet_linear_viscosity", 3.0f);
  NeighborGrid<2> grid;
  grid.build(plain.positions(), s.radius);
  applyViscosity(plain, grid, s, 0.01);
  applyViscosity(curved, grid, s, 0.01);
  EXPECT_EQ(plain.velocities()[0][0], curved.velocities()[0][0]);
  EXPECT_LT(plain.velocities()[0][0], 1.0);  // the impulse acted
  // A per-particle sigma of 0 and 6 averages to 3: the same impulse again.
  ParticleSet<2> mixed = approachingPair();
  auto sigma = mixed.addAttribute("clavet_linear_viscosity", 0.0f);
  sigma[1] = 6.0f;
  applyViscosity(mixed, grid, s, 0.01);
  EXPECT_EQ(plain.velocities()[0][0], mixed.velocities()[0][0]);
}

TEST(ThermalCoupling, SolidParticlesTakeNoShareOfPairCorrections) {
  ClavetSettings s;
  s.radius = 0.1;
  s.linearViscosity = 3.0;
  ParticleSet<2> p = approachingPair();
  auto state = p.addAttribute("state", 0.0f);
  state[0] = 1.0f;
  NeighborGrid<2> grid;
  grid.build(p.positions(), s.radius);
  applyViscosity(p, grid, s, 0.01);
  EXPECT_EQ(p.velocities()[0][0], 1.0);    // the solid keeps its velocity (infinite mass)
  EXPECT_GT(p.velocities()[1][0], -1.0);   // the molten one takes the whole impulse
  // Density relaxation: two overlapping particles (rest density 0: pure repulsion), the solid one stays put.
  s.restDensity = 0.0;
  ParticleSet<2> q;
  q.add(Vec<2>{0.0, 0.0}, Vec<2>{}, 1.0);
  q.add(Vec<2>{0.01, 0.0}, Vec<2>{}, 1.0);
  q.addAttribute("state", 0.0f)[0] = 1.0f;
  predictPositions(q, 0.01);
  grid.build(q.positions(), s.radius);
  doubleDensityRelaxation(q, grid, s, 0.01);
  EXPECT_EQ(q.positions()[0][0], 0.0);
  EXPECT_GT(q.positions()[1][0], 0.01);
}

TEST(ThermalCoupling, AgeCurvesAndAgeDrivenFreezing) {
  ThermalSettings s;
  s.surface.radiation = false;
  s.surface.convection = 0.0;
  s.solidifyAge = 2.0;
  s.coefficients.push_back({"clavet_linear_viscosity", Curve{CurveInput::Age, {{0.0, 1.0}, {2.0, 5.0}}}});
  ThermalStage<2> stage(s, 0.02, 0.05);
  ParticleSet<2> p;
  stage.attach(p);
  p.add(Vec<2>{}, Vec<2>{}, 1.0);
  stage.initialise(p, 0, s.material.eruptionTemperature);
  p.ages()[0] = 1.0f;
  (void)stage.afterModelStep(p, {}, 0.01);
  EXPECT_FLOAT_EQ(p.attribute("clavet_linear_viscosity")[0], 3.0f);
  EXPECT_EQ(p.attribute(kState)[0], 0.0f);
  p.ages()[0] = 2.5f;
  (void)stage.afterModelStep(p, {}, 0.01);
  EXPECT_FLOAT_EQ(p.attribute("clavet_linear_viscosity")[0], 5.0f);
  EXPECT_EQ(p.attribute(kState)[0], 1.0f);  // frozen by age while still hot
  EXPECT_GT(p.attribute(kTemperature)[0], s.material.solidusTemperature);
}


// A model step that reorders the particles (the SPH model puts prescribed particles last for a
// caller without Simulation's sort) still gets each solid back to its own start position and at
// rest, by id; a molten particle keeps the model's move.
TEST(ThermalCoupling, SolidsAreHeldByIdWhenTheModelReordersParticles) {
  ThermalSettings s;
  s.surface.radiation = false;
  s.surface.convection = 0.0;
  ThermalStage<2> stage(s, 0.02, 0.05);
  ParticleSet<2> p;
  stage.attach(p);
  for (int k = 0; k < 4; ++k) p.add(Vec<2>{{0.1 * k, 0.0}}, Vec<2>{}, 1.0);
  stage.initialise(p, 0, s.material.eruptionTemperature);
  p.attribute(kState)[1] = 1.0f;  // solid, at x = 0.1
  p.attribute(kState)[2] = 1.0f;  // solid, at x = 0.2
  stage.beforeModelStep(p);
  for (Vec<2>& x : p.positions()) x[1] += 0.5;  // the model moves everything
  for (Vec<2>& v : p.velocities()) v[1] = 1.0;
  const std::vector<std::uint32_t> order = {3, 2, 1, 0};
  p.permute(order);
  (void)stage.afterModelStep(p, {}, 0.01);
  for (std::size_t i = 0; i < p.size(); ++i) {
    const std::uint32_t id = p.ids()[i];
    const bool solid = id == 1 || id == 2;
    EXPECT_EQ(p.positions()[i][0], 0.1 * id) << "id " << id;
    EXPECT_EQ(p.positions()[i][1], solid ? 0.0 : 0.5) << "id " << id;
    EXPECT_EQ(p.velocities()[i][1], solid ? 0.0 : 1.0) << "id " << id;
  }
}

}  // namespace
}  // namespace molten
