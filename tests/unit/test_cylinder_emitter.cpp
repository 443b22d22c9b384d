// Cylinder fill emitter: particle count against the volume pi r^2 h / s^3, every particle inside,
// every lattice point inside filled, tilted axes, the 2D rectangle, and strict scene keys.
#include <gtest/gtest.h>

#include <cmath>

#include "sim/emitters.h"
#include "scene/scene.h"

namespace molten {
namespace {

EmitterDesc cylinder(Vec3d base, Vec3d axis, double radius, double height, double spacing) {
  EmitterDesc e;
  e.kind = EmitterKind::Cylinder;
  e.center = base;
  e.axis = axis;
  e.radius = radius;
  e.height = height;
  e.spacing = spacing;
  return e;
}

template <int D>
ParticleSet<D> filled(const EmitterDesc& e) {
  Emitter<D> emitter(e, 2700.0);
  ParticleSet<D> p;
  emitter.emit(p, 0.0, 0.01);
  EXPECT_EQ(emitter.emit(p, 0.01, 0.01), 0u);  // a fill happens once
  return p;
}

/// Distance along the axis and squared distance from it.
template <int D>
std::pair<double, double> cylindrical(const EmitterDesc& e, const Vec<D>& x) {
  const Vec<D> rel = x - fromComponents<D>(e.center), a = fromComponents<D>(e.axis);
  const double along = dot(rel, a);
  return {along, squaredNorm(rel - a * along)};
}

TEST(CylinderEmitter, UprightCountMatchesTheVolumeAndEveryParticleIsInside) {
  const EmitterDesc e = cylinder({0.3, -0.2, 0.05}, {0, 0, 1}, 0.1, 0.15, 0.01);
  const ParticleSet<3> p = filled<3>(e);
  // r = 10 s: the lattice count of a disc differs from pi r^2 / s^2 by O(r / s) points (Gauss's
  // circle problem); 316 points per layer here (+0.6 %), 15 layers. Tolerance 3 %.
  const double expected = M_PI * 0.1 * 0.1 * 0.15 / std::pow(0.01, 3);
  std::printf("upright cylinder: %zu particles, pi r^2 h / s^3 = %.1f\n", p.size(), expected);
  EXPECT_NEAR(double(p.size()), expected, 0.03 * expected);
  EXPECT_EQ(p.size(), 316u * 15u);
  double lowest = 1e9, highest = -1e9;
  for (const Vec3& x : p.positions()) {
    const auto [along, off2] = cylindrical<3>(e, x);
    EXPECT_GE(along, 0.0);
    EXPECT_LE(along, 0.15);
    EXPECT_LE(off2, 0.1 * 0.1 * (1 + 1e-12));
    lowest = std::min(lowest, x[2]);
    highest = std::max(highest, x[2]);
  }
  EXPECT_NEAR(lowest, 0.05 + 0.005, 1e-12);  // the bottom layer half a spacing above the base
  EXPECT_NEAR(highest, 0.05 + 0.15 - 0.005, 1e-12);
}

TEST(CylinderEmitter, TiltedAxisFillsEveryLatticePointInsideAndNoneOutside) {
  const double s = 0.02, r = 0.12, h = 0.3;
  const double c = 1.0 / std::sqrt(3.0);
  const EmitterDesc e = cylinder({0, 0, 0}, {c, c, c}, r, h, s);
  const ParticleSet<3> p = filled<3>(e);
  for (const Vec3& x : p.positions()) {
    const auto [along, off2] = cylindrical<3>(e, x);
    EXPECT_TRUE(along >= 0.0 && along <= h && off2 <= r * r) << x[0] << " " << x[1] << " " << x[2];
  }
  // Brute force over a larger lattice with the same origin (the bounds' lower corner): the fill
  // misses no point inside.
  const double lo[3] = {-r * std::sqrt(1 - c * c), -r * std::sqrt(1 - c * c), -r * std::sqrt(1 - c * c)};
  std::size_t inside = 0;
  for (int i = -2; i < 40; ++i)
    for (int j = -2; j < 40; ++j)
      for (int k = -2; k < 40; ++k) {
        const Vec3 y{{lo[0] + (i + 0.5) * s, lo[1] + (j + 0.5) * s, lo[2] + (k + 0.5) * s}};
        const auto [along, off2] = cylindrical<3>(e, y);
        if (along >= 0.0 && along <= h && off2 <= r * r) ++inside;
      }
  const double expected = M_PI * r * r * h / (s * s * s);
  std::printf("tilted cylinder: %zu particles, lattice points inside %zu, pi r^2 h / s^3 = %.1f\n", p.size(),
              inside, expected);
  EXPECT_EQ(p.size(), inside);
  EXPECT_NEAR(double(p.size()), expected, 0.05 * expected);  // r = 6 s, oblique lattice: 5 %
}

TEST(CylinderEmitter, InTwoDimensionsIsTheRectangleThroughTheAxis) {
  const EmitterDesc e = cylinder({0.0, 0.0, 0.0}, {0, 1, 0}, 0.1, 0.15, 0.01);
  const ParticleSet<2> p = filled<2>(e);
  EXPECT_EQ(p.size(), 20u * 15u);  // 2 r / s columns, h / s rows: exact
  for (const Vec2& x : p.positions()) {
    EXPECT_LE(std::abs(x[0]), 0.1);
    EXPECT_GE(x[1], 0.0);
    EXPECT_LE(x[1], 0.15);
  }
}

TEST(CylinderEmitter, JitterKeepsParticlesWithinTheJitterOfTheRegion) {
  EmitterDesc e = cylinder({0, 0, 0}, {0, 0, 1}, 0.1, 0.1, 0.01);
  e.jitter = 0.2;
  const ParticleSet<3> p = filled<3>(e);
  EXPECT_EQ(p.size(), 316u * 10u);  // jitter moves points, never adds or drops them
  const double slack = 0.2 * 0.01 * std::sqrt(3.0);
  for (const Vec3& x : p.positions()) {
    EXPECT_LE(std::hypot(x[0], x[1]), 0.1 + slack);
    EXPECT_GE(x[2], -slack);
    EXPECT_LE(x[2], 0.1 + slack);
  }
}

nlohmann::json sceneWith(const nlohmann::json& emitter, int dimension = 3) {
  nlohmann::json j = nlohmann::json::parse(R"({"name": "c", "time": {"frames": 1}, "particle_spacing": 0.01,
    "model": {"type": "sph"}, "output": {"directory": "x"}})");
  j["dimension"] = dimension;
  j["emitters"] = nlohmann::json::array({emitter});
  return j;
}

nlohmann::json without(nlohmann::json j, const std::string& key) {
  j.erase(key);
  return j;
}

nlohmann::json with(nlohmann::json j, const std::string& key, const nlohmann::json& value) {
  j[key] = value;
  return j;
}

std::string errorOf(const nlohmann::json& j) {
  const Result<Scene> s = parseScene(j, "c.json");
  return s.ok() ? std::string("(parsed)") : s.error().message;
}

TEST(CylinderEmitter, SceneKeysParseWithDefaultsAndRejectBadKeys) {
  const nlohmann::json good = {{"type", "cylinder"}, {"base", {0, 0, 0}}, {"radius", 0.1}, {"height", 0.2}};
  const Result<Scene> ok = parseScene(sceneWith(good), "c.json");
  ASSERT_TRUE(ok.ok()) << ok.error().message;
  EXPECT_EQ(ok->emitters[0].kind, EmitterKind::Cylinder);
  EXPECT_EQ(ok->emitters[0].axis, (Vec3d{0, 0, 1}));  // up: the last axis
  nlohmann::json flat = good;
  flat["base"] = {0, 0};
  const Result<Scene> ok2 = parseScene(sceneWith(flat, 2), "c.json");
  ASSERT_TRUE(ok2.ok()) << ok2.error().message;
  EXPECT_EQ(ok2->emitters[0].axis, (Vec3d{0, 1, 0}));
  nlohmann::json tilted = good;
  tilted["axis"] = {3, 0, 4};
  const Result<Scene> ok3 = parseScene(sceneWith(tilted), "c.json");
  ASSERT_TRUE(ok3.ok()) << ok3.error().message;
  EXPECT_NEAR(ok3->emitters[0].axis[0], 0.6, 1e-15);
  EXPECT_NEAR(ok3->emitters[0].axis[2], 0.8, 1e-15);

  const std::pair<nlohmann::json, std::vector<std::string>> cases[] = {
      {without(good, "radius"), {"c.json", "emitters[0].radius"}},
      {without(good, "base"), {"c.json", "emitters[0].base"}},
      {with(good, "height", -0.1), {"c.json", "emitters[0].height", "> 0"}},
      {with(good, "axis", nlohmann::json::array({0, 0, 0})), {"c.json", "emitters[0].axis", "zero vector"}},
      {with(good, "axis", nlohmann::json::array({0, 1})), {"c.json", "emitters[0].axis"}},
      {with(good, "center", nlohmann::json::array({0, 0, 0})), {"c.json", "emitters[0].center", "unknown key"}},
  };
  for (const auto& [emitter, needles] : cases) {
    const std::string message = errorOf(sceneWith(emitter));
    EXPECT_EQ(message.find('\n'), std::string::npos) << message;
    for (const std::string& n : needles) EXPECT_NE(message.find(n), std::string::npos) << n << " in: " << message;
  }
}

}  // namespace
}  // namespace molten
