// The thermal stage inside an SPH scene (issue 15): conduction spans the SPH support (the model's
// interaction radius, whatever the spacing) and the coupled run matches the closed forms of
// shared/docs/lava_physics.md §4 at spacings of 1, 0.1 and 0.01 m:
//  - a lone particle, a parcel of mass m = rho s^3 with one exposed face A = s^2, cools by
//    c m dT/dt = -eps sigma A (T^4 - Ta^4) (integrated here by RK4 in fine steps);
//  - two blocks in contact at x = 0, at T1 and T2, follow
//    T = (T1 + T2)/2 + (T1 - T2)/2 erf(x / (2 sqrt(kappa t))), kappa = k / (rho c).
// Radiation is off for the blocks, gravity is zero: only heat moves.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <string>

#include <nlohmann/json.hpp>

#include "sim/simulation.h"

namespace molten {
namespace {

constexpr double kRho = 2700.0, kHeat = 1150.0, kConductivity = 2.0, kEmissivity = 0.95;

nlohmann::json thermalScene(int dimension, double spacing, double timeScale, bool radiation, int frames) {
  const double ambient = 300.0;
  nlohmann::json g = nlohmann::json::array();
  for (int k = 0; k < dimension; ++k) g.push_back(0.0);
  return {
      {"name", "sph_thermal"}, {"dimension", dimension},
      {"time", {{"fps", 24}, {"frames", frames}, {"substeps", 8}}},
      {"gravity", g}, {"particle_spacing", spacing},
      {"model", {{"type", "sph"}}},
      {"thermal",
       {{"material",
         {{"density", kRho}, {"heat_capacity", kHeat}, {"conductivity", kConductivity},
          {"emissivity", kEmissivity}, {"eruption_temperature", 1400.0}, {"solidus_temperature", 700.0},
          {"latent_heat", 0.0}, {"viscosity_law", "arrhenius"}, {"reference_viscosity", 100.0},
          {"arrhenius_slope", 0.0}}},
        {"ambient_temperature", ambient}, {"radiation", radiation}, {"convection", 0.0},
        {"time_scale", timeScale}}},
      {"output", {{"directory", "out/sph_thermal"}}}};
}

nlohmann::json box(int dimension, double x0, double x1, double width, double temperature) {
  nlohmann::json lo = {x0, 0.0}, hi = {x1, width};
  if (dimension == 3) {
    lo.push_back(0.0);
    hi.push_back(width);
  }
  return {{"name", "block"}, {"type", "box"}, {"min", lo}, {"max", hi}, {"temperature", temperature}};
}

/// dT/dt of the lone parcel, K/s.
double parcelRate(double T, double spacing) {
  const double Ta = 300.0;
  return -kEmissivity * kStefanBoltzmann * (std::pow(T, 4) - std::pow(Ta, 4)) / (kRho * kHeat * spacing);
}

double parcelReference(double T0, double spacing, double t) {
  const int n = 20000;
  const double h = t / n;
  double T = T0;
  for (int k = 0; k < n; ++k) {
    const double a = parcelRate(T, spacing), b = parcelRate(T + 0.5 * h * a, spacing);
    const double c = parcelRate(T + 0.5 * h * b, spacing), d = parcelRate(T + h * c, spacing);
    T += h / 6.0 * (a + 2.0 * b + 2.0 * c + d);
  }
  return T;
}

class SphThermal : public ::testing::TestWithParam<double> {};

TEST_P(SphThermal, LoneParticleCoolsAsTheLumpedRadiativeParcel) {
  const double s = GetParam(), T0 = 1400.0, frames = 96;
  // Thermal time of two cooling times 1 / (3 k T0^3), k = eps sigma / (rho c s), at any spacing.
  const double coolingTime = kRho * kHeat * s / (3.0 * kEmissivity * kStefanBoltzmann * std::pow(T0, 3));
  const double simulated = frames / 24.0, timeScale = 2.0 * coolingTime / simulated;
  nlohmann::json j = thermalScene(3, s, timeScale, true, int(frames));
  j["emitters"] = {box(3, 0.0, s, s, T0)};
  auto scene = parseScene(j, "sph_thermal.json");
  ASSERT_TRUE(scene) << scene.error().message;
  EXPECT_DOUBLE_EQ(interactionRadius(scene->model), 2.0 * s);  // the SPH support, not another model's
  Simulation<3> sim(scene.value());
  for (int f = 0; f < frames; ++f) ASSERT_TRUE(sim.advanceFrame().finite) << "frame " << f;
  ASSERT_EQ(sim.particles().size(), 1u);
  const double T = sim.particles().attribute(kTemperature)[0];
  const double exact = parcelReference(T0, s, sim.time() * timeScale);
  std::printf("SPH + thermal, s = %g m: lone particle %.3f K, lumped parcel %.3f K (%+.3f %%)\n", s, T, exact,
              100.0 * (T / exact - 1.0));
  EXPECT_LT(std::abs(T / exact - 1.0), 0.005);
  EXPECT_LT(T, 0.8 * T0);  // it really cooled
}

/// Two blocks at T1 and T2 against erf after `frames` frames of a thermal step of `stepOverKappa`
/// s^2 / kappa (8 steps a frame). Returns the NRMSE and the worst error over the middle rows, as
/// fractions of T1 - T2, and the explicit sub-steps the stage took per step.
struct ErfFit {
  double nrmse = 1.0, worst = 1.0;
  int subSteps = 0;
};

ErfFit twoBlocksAgainstErf(double s, double stepOverKappa, int frames) {
  const double T1 = 1400.0, T2 = 1000.0;
  const int half = 24, rows = 9;
  const double kappa = kConductivity / (kRho * kHeat), dt = 1.0 / (24.0 * 8.0);
  const double timeScale = stepOverKappa * s * s / kappa / dt;
  nlohmann::json j = thermalScene(2, s, timeScale, false, frames);
  j["emitters"] = {box(2, 0.0, half * s, rows * s, T1), box(2, -half * s, 0.0, rows * s, T2)};
  j["emitters"][1]["name"] = "cold";
  auto scene = parseScene(j, "sph_thermal.json");
  EXPECT_TRUE(scene) << scene.error().message;
  ErfFit r;
  if (!scene) return r;
  Simulation<2> sim(scene.value());
  for (int f = 0; f < frames; ++f) {
    const FrameReport report = sim.advanceFrame();
    EXPECT_TRUE(report.finite) << "frame " << f << ": " << (report.failure ? report.failure : "");
    if (!report.finite) return r;
  }
  r.subSteps = sim.thermalReport().subSteps;
  const double t = sim.time() * timeScale, length = 2.0 * std::sqrt(kappa * t);
  const auto x = sim.particles().positions();
  const auto T = sim.particles().attribute(kTemperature);
  double sum2 = 0.0, worst = 0.0;
  int count = 0;
  for (std::size_t i = 0; i < x.size(); ++i) {
    if (std::abs(x[i][1] - 0.5 * rows * s) > 1.6 * s || std::abs(x[i][0]) > (half - 4) * s) continue;  // middle rows
    const double exact = 0.5 * (T1 + T2) + 0.5 * (T1 - T2) * std::erf(x[i][0] / length);
    const double e = (T[i] - exact) / (T1 - T2);
    sum2 += e * e;
    worst = std::max(worst, std::abs(e));
    ++count;
  }
  EXPECT_GT(count, 100);
  r.nrmse = std::sqrt(sum2 / std::max(count, 1));
  r.worst = worst;
  std::printf("SPH + thermal, s = %g m, thermal step %g s^2/kappa (%d sub-steps): two blocks against erf, NRMSE "
              "%.3f %%, worst %.3f %% of T1 - T2 (%d particles, diffusion length %.1f spacings)\n", s, stepOverKappa,
              r.subSteps, 100.0 * r.nrmse, 100.0 * worst, count, length / s);
  return r;
}

// Thermal step 0.05 s^2 / kappa (explicit conduction, well inside its limit); 768 steps give a
// diffusion length 2 sqrt(kappa t) of 12 spacings.
TEST_P(SphThermal, TwoBlocksInContactFollowErf) {
  const ErfFit r = twoBlocksAgainstErf(GetParam(), 0.05, 96);
  EXPECT_EQ(r.subSteps, 1);
  EXPECT_LT(r.nrmse, 0.02);
  EXPECT_LT(r.worst, 0.04);
}

// A thermal step 20 times the explicit limit (1 s^2 / kappa against 0.1 s^2 / kappa, e.g. a large
// thermal.time_scale) is taken in 10 sub-steps: stable, and the same diffusion length in a tenth
// of the frames matches erf as well. In one step it would be unstable (FTCS: 0.25 s^2 / kappa in 2D).
TEST(SphThermalStability, AStepBeyondTheExplicitLimitIsSubCycled) {
  const ErfFit r = twoBlocksAgainstErf(0.1, 1.0, 5);
  EXPECT_EQ(r.subSteps, 10);
  EXPECT_LT(r.nrmse, 0.02);
  EXPECT_LT(r.worst, 0.04);
}

INSTANTIATE_TEST_SUITE_P(Spacings, SphThermal, ::testing::Values(1.0, 0.1, 0.01),
                         [](const auto& info) { return "spacing_" + std::to_string(int(std::round(-std::log10(info.param)))); });

// mu(T) and tau0(T) come from thermal.material: the model's constants next to a thermal section
// are errors that name both keys.
TEST(SphThermalScene, ModelViscosityNextToThermalIsAnError) {
  for (const char* key : {"viscosity", "yield_stress"}) {
    nlohmann::json j = thermalScene(2, 0.1, 1.0, true, 4);
    j["emitters"] = {box(2, 0.0, 1.0, 0.5, 1400.0)};
    j["model"][key] = 100.0;
    auto scene = parseScene(j, "sph_thermal.json");
    ASSERT_FALSE(scene) << key;
    const std::string& message = scene.error().message;
    EXPECT_NE(message.find(std::string("model.") + key), std::string::npos) << message;
    EXPECT_NE(message.find("thermal.material"), std::string::npos) << message;
  }
}

// A non-finite value in any attribute stops the run like a divergence does, naming the attribute.
TEST(SphThermalFinite, ANanTemperatureStopsTheStepAndIsNamed) {
  nlohmann::json j = thermalScene(2, 0.1, 1.0, true, 4);
  j["emitters"] = {box(2, 0.0, 1.0, 0.5, 1400.0)};
  auto scene = parseScene(j, "sph_thermal.json");
  ASSERT_TRUE(scene) << scene.error().message;
  Simulation<2> sim(scene.value());
  ASSERT_TRUE(sim.advanceFrame().finite);
  sim.particles().attribute(kTemperature)[7] = std::nanf("");
  const FrameReport report = sim.advanceFrame();
  EXPECT_FALSE(report.finite);
  ASSERT_NE(report.failure, nullptr);
  EXPECT_NE(std::string(report.failure).find("temperature"), std::string::npos) << report.failure;
  EXPECT_EQ(report.steps, 1);  // stopped at the first step that saw it
}

}  // namespace
}  // namespace molten
