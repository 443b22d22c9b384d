// Contacts with sampled and animated colliders (Clavet 2005 Sec. 6 with friction): a particle on a
// slope accelerates at g sin(theta) without friction and stays put with mu = 1, on every shape;
// a keyframed box stirring a pool never leaves a particle inside a body; a rotating body's
// contact velocity is omega x r.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "core/collider.h"
#include "models/clavet.h"
#include "sim/simulation.h"

namespace molten {
namespace {

constexpr double kTheta = 25.0 * M_PI / 180.0, kG = 9.81;

/// Slopes through the origin with outward normal (sin t, 0, cos t), downhill along +x.
Collider<3> slope(const std::string& kind, double mu) {
  Collider<3> c;
  c.name = kind;
  c.friction = mu;
  const Vec3 n{{std::sin(kTheta), 0.0, std::cos(kTheta)}};
  if (kind == "plane") {
    c.shape = ColliderShape::Plane;
    c.normal = n;
  } else if (kind == "heightfield") {
    std::vector<double> h;
    for (int j = 0; j < 9; ++j)
      for (int i = 0; i < 33; ++i) h.push_back(-std::tan(kTheta) * (-4.0 + 0.25 * i));
    c.shape = ColliderShape::Heightfield;
    c.terrain = std::make_shared<HeightGrid>(33, 9, -4.0, -1.0, 0.25, h);
  } else if (kind == "mesh") {  // a slab whose top face is the slope
    TriangleMesh m;
    const Rot3 r = rotationFromEulerDegrees(Vec3{{0.0, 25.0, 0.0}});
    for (int k = 0; k < 8; ++k)
      m.vertices.push_back(apply(r, Vec3{{k & 1 ? 4.0 : -4.0, k & 2 ? 1.0 : -1.0, k & 4 ? 0.0 : -1.0}}));
    const std::uint32_t q[6][4] = {{0, 2, 3, 1}, {4, 5, 7, 6}, {0, 1, 5, 4}, {2, 6, 7, 3}, {0, 4, 6, 2}, {1, 3, 7, 5}};
    for (const auto& f : q) {
      m.triangles.push_back({f[0], f[1], f[2]});
      m.triangles.push_back({f[0], f[2], f[3]});
    }
    c.shape = ColliderShape::Mesh;
    c.mesh = std::make_shared<SdfGrid>(SdfGrid::fromMesh(m, 0.1, 0.3));
  } else {  // "rotated box": an axis-aligned box turned by a (constant) keyframed pose
    c.shape = ColliderShape::Box;
    c.point = Vec3{{0.0, 0.0, -0.5}};
    c.halfExtents = Vec3{{4.0, 1.0, 0.5}};
    c.motion.keys = {ColliderKey{0.0, Vec3{}, Vec3{{0.0, 25.0, 0.0}}}};
    c.advance(0.0);
  }
  return c;
}

struct Slide {
  double accelerationFromSpeed, accelerationFromDistance, distance;
};

/// One particle released at rest on the slope, stepped for 1 s by the Clavet model.
Slide slide(const Collider<3>& body) {
  ClavetSettings s;
  s.radius = 0.1;
  s.collisionMargin = 0.01;
  ClavetModel<3> model(s);
  const Vec3 t{{std::cos(kTheta), 0.0, -std::sin(kTheta)}}, n{{std::sin(kTheta), 0.0, std::cos(kTheta)}};
  ParticleSet<3> p;
  const Vec3 start = t * -2.0 + n * s.collisionMargin;
  p.add(start, Vec3{}, 1.0);
  const std::vector<Collider<3>> bodies{body};
  const double dt = 1e-3, T = 1.0;
  for (int k = 0; k < 1000; ++k) model.step(p, bodies, Vec3{{0.0, 0.0, -kG}}, dt);
  const double along = dot(p.positions()[0] - start, t);
  return {dot(p.velocities()[0], t) / T, 2.0 * along / (T * T), along};
}

// Must-show 1: mu = 0 accelerates at g sin(theta) (+-2 %), mu = 1 does not slide.
TEST(SlopeContact, FrictionlessSlideAcceleratesAtGSinTheta) {
  const double expected = kG * std::sin(kTheta);
  for (const char* kind : {"plane", "heightfield", "mesh", "rotated box"}) {
    const Slide r = slide(slope(kind, 0.0));
    std::printf("%-12s a/(g sin theta) = %.5f (speed), %.5f (distance)\n", kind, r.accelerationFromSpeed / expected,
                r.accelerationFromDistance / expected);
    EXPECT_NEAR(r.accelerationFromSpeed / expected, 1.0, 0.02) << kind << ": a = " << r.accelerationFromSpeed;
    // Position-based steps: x_n = a dt^2 n(n+1)/2, so the distance runs ahead by (1 + dt/T).
    EXPECT_NEAR(r.accelerationFromDistance / expected, 1.0, 0.02) << kind << ": a = " << r.accelerationFromDistance;
  }
}

TEST(SlopeContact, FullFrictionDoesNotSlide) {
  for (const char* kind : {"plane", "heightfield", "mesh", "rotated box"}) {
    const Slide r = slide(slope(kind, 1.0));
    std::printf("%-12s mu = 1: slid %.3g m in 1 s\n", kind, r.distance);
    EXPECT_LT(std::abs(r.distance), 1e-6) << kind << ": slid " << r.distance << " m";
  }
}

TEST(AnimatedCollider, ContactVelocityOfARotatingBodyIsOmegaCrossR) {
  Collider<3> c;
  c.shape = ColliderShape::Box;
  c.point = Vec3{{1.0, 0.0, 0.0}};
  c.halfExtents = Vec3{{0.5, 0.5, 0.5}};
  c.motion.pivot = Vec3{{1.0, 0.0, 0.0}};
  c.motion.keys = {ColliderKey{0.0, Vec3{}, Vec3{}}, ColliderKey{2.0, Vec3{{0.2, 0, 0}}, Vec3{{0, 0, 90.0}}}};
  c.advance(0.0);
  for (int k = 0; k < 10; ++k) c.advance(0.01);
  const double omega = 0.25 * M_PI;  // 90 degrees in 2 s
  EXPECT_NEAR(c.angularVelocity[2], omega, 1e-9);
  const Vec3 x{{1.01 + 0.5, 0.0, 0.0}};  // 0.5 m out from the pivot, which moved 0.01 m
  const Vec3 v = c.velocityAt(x);
  EXPECT_NEAR(v[0], 0.1, 1e-9);                          // translation 0.2 m in 2 s
  EXPECT_NEAR(v[1], omega * 0.5, 1e-9);
  // The box turned by 4.5 degrees: a corner point's distance follows the rotated shape.
  const Rot3 r = rotationFromEulerDegrees(Vec3{{0, 0, 4.5}});
  const Vec3 corner = apply(r, Vec3{{0.5, 0.5, 0.5}}) + Vec3{{1.01, 0.0, 0.0}};
  EXPECT_NEAR(c.distance(corner), 0.0, 1e-12);
}

// Must-show 1: no particle ends a step inside a collider while a keyframed box sweeps a pool.
TEST(AnimatedCollider, NoParticleEndsInsideAMovingBox) {
  const nlohmann::json scene = nlohmann::json::parse(R"({
    "name": "stir", "dimension": 3, "time": {"fps": 24, "frames": 24, "substeps": 8},
    "particle_spacing": 0.04, "density": 1000,
    "model": {"type": "clavet", "radius": 0.1, "linear_viscosity": 2, "quadratic_viscosity": 1},
    "emitters": [{"type": "box", "min": [-0.6, -0.3, 0.0], "max": [0.6, 0.3, 0.2]}],
    "colliders": [
      {"name": "tank", "type": "box", "center": [0, 0, 0.3], "size": [1.6, 0.8, 0.6], "inside": true},
      {"name": "paddle", "type": "box", "center": [-0.45, 0, 0.2], "size": [0.12, 0.3, 0.3], "friction": 0.5,
       "keys": [{"time": 0, "translate": [0, 0, 0]},
                {"time": 0.2, "translate": [0.9, 0, 0], "rotate": [0, 0, 60]},
                {"time": 0.5, "translate": [0.45, 0, 0.05], "rotate": [0, 0, 0]}]}],
    "output": {"directory": "unused"}})");
  const Result<Scene> parsed = parseScene(scene, "stir.json");
  ASSERT_TRUE(parsed.ok()) << parsed.error().message;
  Simulation<3> sim(parsed.value());
  std::size_t inside = 0, pushed = 0, tankInside = 0;
  for (int f = 0; f < parsed->time.frames; ++f)
    for (int s = 0; s < parsed->time.substeps; ++s) {
      sim.step(1.0 / (24.0 * 8.0));
      const auto x = sim.particles().positions();
      for (const Vec3& xi : x) {
        for (const Collider<3>& c : sim.colliders()) inside += c.distance(xi) < 0.0;
        if (sim.colliders()[0].distance(xi) < 0.0) ++tankInside;
        pushed += sim.colliders()[1].distance(xi) < 0.03;  // touching the paddle (margin 0.02)
      }
    }
  EXPECT_GT(sim.particles().size(), 1000u);
  EXPECT_GT(pushed, 5000u);  // the paddle really ploughs through the fluid (about 9800 here)
  EXPECT_EQ(inside, 0u) << tankInside << " in the tank's walls";
}

}  // namespace
}  // namespace molten
