// Vents: effusion rate keys, elliptic openings, exit speed from mass conservation, temperature on
// the emitted particles, and no emission into occupied space.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <vector>

#include <nlohmann/json.hpp>

#include "core/attributes.h"
#include "sim/emitters.h"
#include "sim/simulation.h"
#include "scene/scene.h"
#include "scene/vent.h"

namespace molten {
namespace {

EmitterDesc ellipticVent() {
  EmitterDesc e;
  e.kind = EmitterKind::Vent;
  e.center = {0.0, 0.0, 0.0};
  e.radius = 0.3;
  e.radiusB = 0.15;
  e.direction = {0.0, 0.0, 1.0};
  e.majorAxis = {1.0, 1.0, 0.0};
  e.spacing = 0.02;
  e.rateKeys = {{0.0, 0.0}, {1.0, 0.02}, {2.0, 0.01}};  // m^3/s: ramp up, then wane
  e.speedFromRate = true;
  e.temperature = 1400.0;
  return e;
}

TEST(Vent, RateKeysInterpolateLinearlyAndHold) {
  const EmitterDesc e = ellipticVent();
  EXPECT_DOUBLE_EQ(ventRate(e, 0.5), 0.01);
  EXPECT_DOUBLE_EQ(ventRate(e, 1.5), 0.015);
  EXPECT_DOUBLE_EQ(ventRate(e, 7.0), 0.01);
  EXPECT_DOUBLE_EQ(ventSpeed(e, 3, 1.0), 0.02 / (M_PI * 0.3 * 0.15));  // u = Q / A
}

TEST(Vent, EffusedVolumeFollowsTheRateAndParticlesCarryTheTemperature) {
  const EmitterDesc e = ellipticVent();
  Emitter<3> vent(e, 2600.0);
  ParticleSet<3> p;
  const double dt = 1.0 / 240.0;
  double t = 0.0;
  for (int k = 0; k < 480; ++k, t += dt) {
    vent.emit(p, t, dt);
    for (Vec3& x : p.positions()) x[2] += 0.05;  // carried away: the vent stays clear
  }
  // Integral of the keys over [0, 2] s: 0.01 + 0.015 = 0.025 m^3; at most one layer is still owed.
  const double layer = M_PI * 0.3 * 0.15 / (0.02 * 0.02);
  const double volume = double(p.size()) * std::pow(0.02, 3);
  EXPECT_NEAR(volume, 0.025, layer * std::pow(0.02, 3));
  const auto T = p.attribute("temperature");
  ASSERT_EQ(T.size(), p.size());
  for (float v : T) EXPECT_EQ(v, 1400.0f);
  // The ellipse's long axis lies along (1, 1, 0): particles reach 0.3 m that way, 0.15 m across.
  double along = 0.0, across = 0.0;
  for (const Vec3& x : p.positions()) {
    along = std::max(along, std::abs(x[0] + x[1]) / std::sqrt(2.0));
    across = std::max(across, std::abs(x[0] - x[1]) / std::sqrt(2.0));
  }
  EXPECT_NEAR(along, 0.3, 0.02);
  EXPECT_NEAR(across, 0.15, 0.02);
}

/// A lid on the vent: every point of the opening is within the emitter's clearance (0.6 spacing)
/// of a lid particle.
void addLid(ParticleSet<3>& p) {
  for (double x = -0.33; x <= 0.33; x += 0.015)
    for (double y = -0.33; y <= 0.33; y += 0.015) p.add(Vec3{{x, y, 0.0}}, Vec3{}, 1.0);
}

TEST(Vent, EmitsNothingIntoOccupiedSpace) {
  EmitterDesc e = ellipticVent();
  e.rateKeys = {{0.0, 0.02}};
  Emitter<3> vent(e, 2600.0);
  ParticleSet<3> p;
  addLid(p);
  const std::size_t before = p.size();
  double emitted = 0.0;
  for (int k = 0; k < 100; ++k) emitted += double(vent.emit(p, k / 240.0, 1.0 / 240.0));
  EXPECT_EQ(emitted, 0.0);
  EXPECT_EQ(p.size(), before);
  for (Vec3& x : p.positions()) x[2] += 1.0;  // lid lifted: the owed volume comes out (capped at two layers)
  EXPECT_GT(vent.emit(p, 100 / 240.0, 1.0 / 240.0), 300u);
}

// A vent that cannot emit what its curve asks says so: a frozen lid keeps the opening occupied, and
// the shortfall (beyond the one layer a vent may owe) grows with what the curve asks.
TEST(Vent, ABlockedVentReportsItsShortfall) {
  EmitterDesc e = ellipticVent();
  e.rateKeys = {{0.0, 0.02}};
  Emitter<3> vent(e, 2600.0);
  ParticleSet<3> p;
  addLid(p);
  p.addAttribute(kState, 1.0f);  // a frozen lid
  const double dt = 1.0 / 240.0;
  for (int k = 0; k < 240; ++k) vent.emit(p, k * dt, dt);
  const double layer = M_PI * 0.3 * 0.15 / (0.02 * 0.02) * std::pow(0.02, 3);
  EXPECT_NEAR(vent.requestedVolume(), 0.02, 1e-9);  // 1 s at 0.02 m^3/s
  EXPECT_EQ(vent.emittedVolume(), 0.0);
  EXPECT_NEAR(vent.shortfallVolume(), 0.02 - layer, 0.05 * layer);  // the layer: lattice points in the ellipse
}

// What a vent emits moves out at the exit speed (its inflow zone, "inlet" = the vent's id) until
// it is two spacings out, then joins the flow (inlet 0): the vent keeps its rate however hard the
// lava in front is braked.
TEST(Vent, EmittedLavaLeavesAtTheExitSpeedThenJoinsTheFlow) {
  EmitterDesc e = ellipticVent();
  e.rateKeys = {{0.0, 0.02}};
  Emitter<3> vent(e, 2600.0, 3.0f);
  ParticleSet<3> p;
  const double dt = 1.0 / 240.0, speed = ventSpeed(e, 3, 0.0);
  for (int k = 0; k < 120; ++k) {
    vent.emit(p, k * dt, dt);
    const auto mark = p.attribute(kInlet);
    for (std::size_t i = 0; i < p.size(); ++i) {  // a model that moves inlets as walls and brakes the rest hard
      if (mark[i] == 0.0f) p.velocities()[i] *= 0.1;
      p.positions()[i] += p.velocities()[i] * dt;
    }
  }
  ASSERT_GT(p.size(), 1000u);
  vent.emit(p, 120 * dt, dt);
  const auto inlet = p.attribute(kInlet);
  std::size_t driven = 0, released = 0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    const double along = p.positions()[i][2];  // the vent points up from the origin
    if (inlet[i] == 3.0f) {
      ++driven;
      EXPECT_LE(along, 2.0 * 0.02 + 1e-12);
      EXPECT_NEAR(p.velocities()[i][2], speed, 1e-12);
    } else {
      ++released;
      EXPECT_EQ(inlet[i], 0.0f);
      EXPECT_GT(along, 2.0 * 0.02);
    }
  }
  EXPECT_GT(driven, 100u);
  EXPECT_GT(released, 100u);
  EXPECT_NEAR(vent.emittedVolume(), 0.01, 2.0 * 357 * std::pow(0.02, 3));  // 0.5 s at 0.02 m^3/s: it kept up
  // Stopped (its rate at 0), the vent lets its last lava go: nothing stays held in the opening.
  e.rateKeys = {{0.0, 0.0}};
  Emitter<3> stopped(e, 2600.0, 3.0f);
  stopped.emit(p, 0.0, dt);
  for (float mark : p.attribute(kInlet)) EXPECT_EQ(mark, 0.0f);
}

// The simulation names the emitter that falls behind (the manifest's "emission_shortfall" and the
// progress line carry this text) and sums the volumes. The lid is frozen (emitted below the
// solidus), so the vent cannot push it away.
TEST(Vent, FlowReportNamesTheEmitterThatFallsBehind) {
  auto scene = parseScene(nlohmann::json::parse(R"({
    "name": "blocked", "dimension": 3, "time": {"fps": 24, "frames": 24, "substeps": 8},
    "gravity": [0, 0, -9.81], "particle_spacing": 0.05,
    "model": {"type": "clavet"}, "thermal": {"material": {}},
    "emitters": [
      {"name": "lid", "type": "box", "min": [-0.5, -0.5, -0.05], "max": [0.5, 0.5, 0.3], "temperature": 1000},
      {"name": "vent", "type": "vent", "center": [0.025, 0.025, 0.025], "direction": [0, 0, 1], "radius": 0.2, "rate": 0.01}],
    "colliders": [{"name": "ground", "type": "plane", "point": [0, 0, -0.05], "normal": [0, 0, 1]}],
    "output": {"directory": "out/blocked"}})"), "blocked.json");
  ASSERT_TRUE(scene) << scene.error().message;
  Simulation<3> sim(scene.value());
  for (int k = 0; k < 24; ++k) {  // 1 s: the vent asks 0.01 m^3, 80 particles, above its one-layer lag
    const FrameReport f = sim.advanceFrame();
    ASSERT_TRUE(f.finite) << (f.failure ? f.failure : "");
  }
  const FlowReport r = sim.flowReport();
  std::printf("blocked vent: %s; emitted %.5f of %.5f m^3\n", r.shortfall.c_str(), r.emittedVolume, r.requestedVolume);
  EXPECT_NE(r.shortfall.find("emitter 'vent'"), std::string::npos) << r.shortfall;
  EXPECT_EQ(r.shortfall.find("'lid'"), std::string::npos) << r.shortfall;
  EXPECT_NEAR(r.requestedVolume, 7.0 * 20.0 * 20.0 * std::pow(0.05, 3) + 0.01, 1e-9);
  EXPECT_LT(r.emittedVolume, r.requestedVolume);
  EXPECT_GT(r.front, 0.0);
}

TEST(Vent, SceneKeysParseAndRejectBadKeys) {
  const char* base = R"({"name": "v", "time": {"frames": 1}, "particle_spacing": 0.05,
    "model": {"type": "clavet"}, "output": {"directory": "x"},
    "emitters": [{"type": "vent", "center": [0, 0, 0], "radius": 0.2, "radius_b": 0.1, "direction": [0, 0, 1],
                  "rate_keys": [{"time": 0, "rate": 0.01}, {"time": 2, "rate": 0.0}], "temperature": 1350}]})";
  nlohmann::json j = nlohmann::json::parse(base);
  const Result<Scene> ok = parseScene(j, "v.json");
  ASSERT_TRUE(ok.ok()) << ok.error().message;
  EXPECT_EQ(ok->emitters[0].kind, EmitterKind::Vent);
  EXPECT_EQ(ok->emitters[0].temperature, 1350.0);
  EXPECT_TRUE(ok->emitters[0].speedFromRate);
  j["emitters"][0]["rate_keys"][1]["time"] = 0;
  const Result<Scene> order = parseScene(j, "v.json");
  ASSERT_FALSE(order.ok());
  EXPECT_NE(order.error().message.find("emitters[0].rate_keys[1].time"), std::string::npos) << order.error().message;
  j["emitters"][0]["rate"] = 0.1;
  const Result<Scene> both = parseScene(j, "v.json");
  ASSERT_FALSE(both.ok());
  EXPECT_NE(both.error().message.find("give exactly one of rate"), std::string::npos) << both.error().message;
}

TEST(Vent, SitsOnItsSurfaceAlongTheNormal) {
  nlohmann::json j = nlohmann::json::parse(R"({"name": "v", "time": {"frames": 1}, "particle_spacing": 0.05,
    "model": {"type": "clavet"}, "output": {"directory": "x"},
    "emitters": [{"type": "vent", "surface": "slope", "center": [0.3, 0.2, 2.0], "radius": 0.2, "rate": 0.01}],
    "colliders": [{"name": "slope", "type": "plane", "point": [0, 0, 0.5], "normal": [0.6, 0, 0.8]}]})");
  const Result<Scene> s = parseScene(j, "v.json");
  ASSERT_TRUE(s.ok()) << s.error().message;
  const Simulation<3> sim(s.value());
  const EmitterDesc& e = sim.scene().emitters[0];
  // Foot of (0.3, 0.2, 2) on the plane, then one spacing out along n = (0.6, 0, 0.8).
  const double d = 0.6 * 0.3 + 0.8 * (2.0 - 0.5);
  for (int k = 0; k < 3; ++k) {
    const double n = k == 0 ? 0.6 : (k == 2 ? 0.8 : 0.0);
    const double c = (k == 0 ? 0.3 : k == 1 ? 0.2 : 2.0) - n * (d - 0.05);
    EXPECT_NEAR(e.center[k], c, 1e-12) << k;
    EXPECT_NEAR(e.direction[k], n, 1e-12) << k;
  }
  j["emitters"][0]["surface"] = "ground";
  const Result<Scene> bad = parseScene(j, "v.json");
  ASSERT_FALSE(bad.ok());
  EXPECT_EQ(bad.error().message, "v.json: emitters[0].surface: no collider named \"ground\"");
}

}  // namespace
}  // namespace molten

namespace molten {
namespace {

// A nozzle asked for more than one layer per step (1 m/s through 1 cm layers, 1/24 s steps: 4.2
// layers a step) must still emit its flow rate, the layers one spacing apart along the jet.
/// A downward jet at 1 m/s through a 5 cm nozzle at z = 1 m, 1 cm spacing (no flow rate set).
EmitterDesc jet() {
  EmitterDesc e;
  e.kind = EmitterKind::Nozzle;
  e.center = {0.0, 0.0, 1.0};
  e.direction = {0.0, 0.0, -1.0};
  e.radius = 0.05;
  e.spacing = 0.01;
  e.speed = 1.0;
  return e;
}

TEST(Nozzle, SeveralLayersPerStepKeepTheRateAndTheSpacing) {
  EmitterDesc e = jet();
  e.flowRate = M_PI * 0.05 * 0.05 * 1.0;  // the disc at the exit speed: m^3/s
  Emitter<3> nozzle(e, 1000.0);
  ParticleSet<3> p;
  const double dt = 1.0 / 24.0;
  for (int k = 0; k < 24; ++k) {
    nozzle.emit(p, k * dt, dt);
    for (std::size_t i = 0; i < p.size(); ++i) p.positions()[i] += p.velocities()[i] * dt;  // the jet moves on
  }
  const double volume = double(p.size()) * std::pow(0.01, 3), layer = double(p.size()) / 100.0;
  std::printf("nozzle: %zu particles in 1 s, volume %.6f m^3 (asked %.6f)\n", p.size(), volume, e.flowRate);
  EXPECT_NEAR(volume, e.flowRate, 2.0 * layer * std::pow(0.01, 3) + 0.02 * e.flowRate);
  // Layers along the jet: the heights present are one spacing apart (to the 5 % jitter).
  std::vector<double> z;
  for (const Vec3& x : p.positions()) z.push_back(x[2]);
  std::sort(z.begin(), z.end());
  std::vector<double> levels = {z[0]};
  for (double v : z)
    if (v - levels.back() > 0.5 * e.spacing) levels.push_back(v);
  double worst = 0.0;
  for (std::size_t k = 1; k < levels.size(); ++k) worst = std::max(worst, std::abs(levels[k] - levels[k - 1] - e.spacing));
  std::printf("nozzle: %zu layers, largest deviation from one spacing %.4f m\n", levels.size(), worst);
  EXPECT_LT(worst, 0.2 * e.spacing);
}

// A layer due every 2.5 steps (1 m/s through 1 cm layers, 4 ms steps) goes out behind the
// opening by as much as it fell due late in its step, so consecutive layers stay one spacing apart.
// Put at the opening, they left whole steps apart: 0.8 and 1.2 spacings.
TEST(Nozzle, LayersDueBetweenStepsStayOneSpacingApart) {
  EmitterDesc e = jet();
  const std::size_t layer = Emitter<3>(e, 1000.0).layerSize();
  e.flowRate = double(layer) * e.spacing * e.spacing * e.speed;  // one layer per spacing travelled
  Emitter<3> nozzle(e, 1000.0);
  ParticleSet<3> p;
  const double dt = 0.004;
  for (int k = 0; k < 100; ++k) {
    nozzle.emit(p, k * dt, dt);
    for (std::size_t i = 0; i < p.size(); ++i) p.positions()[i] += p.velocities()[i] * dt;
  }
  // Each layer's mean height (its particles are added together; the 5 % jitter averages out).
  std::vector<double> mean;
  for (std::size_t from = 0; from + layer <= p.size(); from += layer) {
    double z = 0.0;
    for (std::size_t i = from; i < from + layer; ++i) z += p.positions()[i][2];
    mean.push_back(z / double(layer));
  }
  ASSERT_GE(mean.size(), 30u);
  double worst = 0.0;
  for (std::size_t k = 1; k < mean.size(); ++k) worst = std::max(worst, std::abs(mean[k] - mean[k - 1] - e.spacing));
  std::printf("nozzle: %zu layers of %zu, largest deviation from one spacing %.5f m\n", mean.size(), layer, worst);
  EXPECT_LT(worst, 0.02 * e.spacing);
}

}  // namespace
}  // namespace molten
