// Wall sampling of the SPH model (Akinci 2012 boundary particles): a box container's corners.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <limits>
#include <memory>
#include <numbers>
#include <set>
#include <tuple>

#include "core/height_grid.h"
#include "models/sph.h"
#include "scene/scene.h"

namespace molten {
namespace {

/// Settings of spacing a and support h = 2a.
SphSettings latticeSettings(double a) {
  SphSettings s;
  s.particleSpacing = a;
  s.radius = 2.0 * a;
  return s;
}

/// A box container (the fluid inside) of the given centre and half sizes.
Collider<3> boxTank(const Vec3& centre, const Vec3& half) {
  Collider<3> tank;
  tank.shape = ColliderShape::Box;
  tank.inside = true;
  tank.point = centre;
  tank.halfExtents = half;
  return tank;
}

/// The floor z = 0 (a plane's default point is the origin).
std::vector<Collider<3>> floorPlane() {
  Collider<3> floor;
  floor.normal = Vec3{{0.0, 0.0, 1.0}};
  return {floor};
}

// A box container with faces on the lattice is sampled as the lattice's own continuation outside
// it, corners included: around the corner (0, 0, 0) of a [0, 1]^3 tank, the samples with all
// three coordinates negative are exactly the layers^3 points (-(i + 1/2) a, -(j + 1/2) a,
// -(k + 1/2) a). Projected onto the rounded offset surfaces of the box's outside they were pulled
// towards the corner, and at 197k particles the 3D dam break's corner particles left the tank.
TEST(SphBoundary, BoxContainerCornersAreTheLatticeContinuation) {
  const double a = 0.05;
  SphSettings s = latticeSettings(a);
  s.boundaryMargin = 0.2;
  const std::vector<Collider<3>> colliders = {boxTank(Vec3{{0.5, 0.5, 0.5}}, Vec3{{0.5, 0.5, 0.5}})};
  const std::vector<Vec3> fluid = {Vec3{{0.025, 0.025, 0.025}}, Vec3{{0.975, 0.975, 0.975}}};
  SphBoundary<3> boundary;
  sampleBoundary<3>(colliders, fluid, s, boundary);
  const int layers = 2;  // h / a
  std::set<std::tuple<long, long, long>> corner;
  for (const Vec3& x : boundary.x) {
    if (!(x[0] < 0.0 && x[1] < 0.0 && x[2] < 0.0)) continue;
    long idx[3];
    for (int k = 0; k < 3; ++k) {
      const double layer = -x[k] / a - 0.5;  // an integer for lattice-continuation samples
      ASSERT_NEAR(layer, std::round(layer), 1e-9) << "sample off the lattice";
      idx[k] = std::lround(layer);
      EXPECT_GE(idx[k], 0);
      EXPECT_LT(idx[k], layers);
    }
    corner.insert({idx[0], idx[1], idx[2]});
  }
  EXPECT_EQ(corner.size(), std::size_t(layers * layers * layers));
  std::size_t cornerSamples = 0;
  for (const Vec3& x : boundary.x) cornerSamples += x[0] < 0.0 && x[1] < 0.0 && x[2] < 0.0;
  EXPECT_EQ(cornerSamples, corner.size());  // no duplicates
}

/// The wall's share of the density of a fluid particle half a spacing above the surface,
/// sum_b V_b W_ib, at 25 points over the surface: its range and mean.
struct WallDensity {
  double lo = 1e9, hi = 0.0, mean = 0.0;
};

WallDensity wallDensity(const std::vector<Collider<3>>& colliders, const SphSettings& s, const Vec3& origin,
                        const Vec3& along, const Vec3& across, const Vec3& normal) {
  const CubicSplineKernel<3> W{s.radius};
  SphBoundary<3> boundary;
  sampleBoundary<3>(colliders, {}, s, boundary);
  computeBoundaryVolumes(boundary, s, W);
  WallDensity r;
  for (int i = 0; i < 5; ++i)
    for (int j = 0; j < 5; ++j) {
      const Vec3 q = origin + along * (0.037 * i - 0.08) + across * (0.029 * j - 0.06) + normal * (0.5 * s.particleSpacing);
      double sum = 0.0;
      for (std::size_t b = 0; b < boundary.x.size(); ++b) sum += boundary.volume[b] * W.W(norm(boundary.x[b] - q));
      r.lo = std::min(r.lo, sum);
      r.hi = std::max(r.hi, sum);
      r.mean += sum / 25.0;
    }
  return r;
}

SphSettings wallSettings() {
  SphSettings s;
  s.particleSpacing = 0.03;
  s.radius = 0.06;
  s.boundaryRegionSet = true;
  s.boundaryMin = {-0.5, -0.5, -0.5};
  s.boundaryMax = {0.5, 0.5, 0.5};
  return s;
}

// Tilted planes are sampled on their own surface (a lattice in the plane): a fluid particle half a
// spacing above sees the flat floor's wall density wherever it is. Lattice points projected onto
// the tilted plane gave 0.33-3.5 times it at 20-45 degrees (a moire of clusters and gaps).
TEST(SphBoundary, TiltedPlanesGiveTheFlatFloorsWallDensity) {
  const SphSettings s = wallSettings();
  double flat = 0.0;
  for (double degrees : {0.0, 20.0, 33.0, 45.0}) {
    const double t = degrees * std::numbers::pi / 180.0;
    Collider<3> ground;
    ground.normal = Vec3{{std::sin(t), 0.0, std::cos(t)}};
    const Vec3 along{{std::cos(t), 0.0, -std::sin(t)}}, across{{0.0, 1.0, 0.0}};
    const WallDensity r = wallDensity({ground}, s, Vec3{}, along, across, ground.normal);
    if (degrees == 0.0) flat = r.mean;
    std::printf("plane tilted %2.0f degrees: wall density %.4f-%.4f, mean %.4f (flat floor %.4f)\n", degrees, r.lo, r.hi,
                r.mean, flat);
    EXPECT_NEAR(r.lo / flat, 1.0, 0.02) << degrees << " degrees";
    EXPECT_NEAR(r.hi / flat, 1.0, 0.02) << degrees << " degrees";
  }
}

// A heightfield (a 25 degree ramp z = x tan 25, on a 0.1 m grid) is sampled in columns along its
// normal, each carrying its footprint's surface area: within 2 % of the flat floor's wall density (0.3 % measured).
TEST(SphBoundary, HeightfieldSlopesGiveTheFlatFloorsWallDensity) {
  const SphSettings s = wallSettings();
  const double slope = std::tan(25.0 * std::numbers::pi / 180.0);
  auto ramp = [&](double k) {
    std::vector<double> h;
    for (int j = 0; j < 21; ++j)
      for (int i = 0; i < 21; ++i) h.push_back(k * (-1.0 + 0.1 * i));
    Collider<3> c;
    c.shape = ColliderShape::Heightfield;
    c.terrain = std::make_shared<HeightGrid>(21, 21, -1.0, -1.0, 0.1, h);
    return c;
  };
  const WallDensity flat = wallDensity({ramp(0.0)}, s, Vec3{}, Vec3{{1, 0, 0}}, Vec3{{0, 1, 0}}, Vec3{{0, 0, 1}});
  const double c = std::cos(std::atan(slope)), sn = std::sin(std::atan(slope));
  const WallDensity r = wallDensity({ramp(slope)}, s, Vec3{}, Vec3{{c, 0, sn}}, Vec3{{0, 1, 0}}, Vec3{{-sn, 0, c}});
  std::printf("heightfield ramp 25 degrees: wall density %.4f-%.4f, mean %.4f (flat %.4f)\n", r.lo, r.hi, r.mean, flat.mean);
  EXPECT_NEAR(flat.lo / flat.mean, 1.0, 0.02);
  EXPECT_NEAR(r.lo / flat.mean, 1.0, 0.02);
  EXPECT_NEAR(r.hi / flat.mean, 1.0, 0.02);
}


bool sameBits(const Vec3& a, const Vec3& b) { return std::memcmp(&a, &b, sizeof(Vec3)) == 0; }

/// The index of the sample of `boundary` at exactly x, or -1.
long sampleAt(const SphBoundary<3>& boundary, const Vec3& x) {
  for (std::size_t b = 0; b < boundary.x.size(); ++b)
    if (sameBits(boundary.x[b], x)) return long(b);
  return -1;
}

// A tank is sampled where the fluid is, not whole: around a 1 m block in the corner of a 4 x 1.5 x 3 m
// tank, within boundary_margin (0.5 m) of it. The samples that the fluid's kernels reach (within h
// of its bounding box) are those of the whole tank's sampling bit for bit, volumes included.
TEST(SphBoundary, ATankIsSampledNearTheFluidOnly) {
  const SphSettings s = latticeSettings(0.05);
  const std::vector<Collider<3>> colliders = {boxTank(Vec3{{2.0, 0.75, 1.5}}, Vec3{{2.0, 0.75, 1.5}})};
  const std::vector<Vec3> fluid = {Vec3{{0.025, 0.025, 0.025}}, Vec3{{0.975, 0.975, 0.975}}};
  const CubicSplineKernel<3> W{s.radius};
  SphBoundary<3> near, whole;
  sampleBoundary<3>(colliders, fluid, s, near);
  computeBoundaryVolumes(near, s, W);
  SphSettings all = s;
  all.boundaryRegionSet = true;
  all.boundaryMin = {-0.5, -0.5, -0.5};
  all.boundaryMax = {4.5, 2.0, 3.5};
  sampleBoundary<3>(colliders, fluid, all, whole);
  computeBoundaryVolumes(whole, all, W);
  std::printf("tank: %zu samples near the fluid, %zu for the whole tank\n", near.x.size(), whole.x.size());
  EXPECT_LT(double(near.x.size()), 0.3 * double(whole.x.size()));
  std::size_t reached = 0;
  for (std::size_t b = 0; b < whole.x.size(); ++b) {
    bool inReach = true;
    for (int k = 0; k < 3; ++k) inReach = inReach && whole.x[b][k] > 0.025 - s.radius && whole.x[b][k] < 0.975 + s.radius;
    if (!inReach) continue;
    ++reached;
    const long m = sampleAt(near, whole.x[b]);
    ASSERT_GE(m, 0) << "a sample within h of the fluid is missing";
    EXPECT_EQ(near.volume[std::size_t(m)], whole.volume[b]);
    EXPECT_EQ(near.depth[std::size_t(m)], whole.depth[b]);
  }
  EXPECT_GT(reached, std::size_t(1000));
}

// The walls grow ahead of the fluid: a fluid that moves on along a floor plane leaves the sampled
// region's reach (boundaryCoversFluid turns false), and sampling again keeps every earlier sample bit
// for bit and gives the moved fluid the same wall density it had. A scene's own region never grows.
TEST(SphBoundary, WallsGrowAheadOfTheFluid) {
  const SphSettings s = latticeSettings(0.05);
  const std::vector<Collider<3>> colliders = floorPlane();
  const CubicSplineKernel<3> W{s.radius};
  auto wallDensityAt = [&](const SphBoundary<3>& boundary, const Vec3& q) {
    double sum = 0.0;
    for (std::size_t b = 0; b < boundary.x.size(); ++b) sum += boundary.volume[b] * W.W(norm(boundary.x[b] - q));
    return sum;
  };
  std::vector<Vec3> fluid = {Vec3{{0.025, 0.025, 0.025}}, Vec3{{0.225, 0.225, 0.225}}};
  SphBoundary<3> first;
  sampleBoundary<3>(colliders, fluid, s, first);
  computeBoundaryVolumes(first, s, W);
  EXPECT_TRUE(boundaryCoversFluid<3>(colliders, fluid, s, first));
  const double before = wallDensityAt(first, fluid[0]);
  EXPECT_GT(before, 0.1);
  for (Vec3& x : fluid) x[0] += 0.4;  // nearer the region's edge (0.725 m) than two kernel radii and spacings
  EXPECT_FALSE(boundaryCoversFluid<3>(colliders, fluid, s, first));
  SphBoundary<3> grown = first;
  sampleBoundary<3>(colliders, fluid, s, grown);
  computeBoundaryVolumes(grown, s, W);
  EXPECT_TRUE(boundaryCoversFluid<3>(colliders, fluid, s, grown));
  for (int k = 0; k < 3; ++k) {
    EXPECT_LE(grown.regionLo[k], first.regionLo[k]);
    EXPECT_GE(grown.regionHi[k], first.regionHi[k]);
  }
  EXPECT_GE(grown.regionHi[0], 0.625 + 0.5);
  for (const Vec3& x : first.x) ASSERT_GE(sampleAt(grown, x), 0) << "an earlier sample is gone";
  EXPECT_NEAR(wallDensityAt(grown, fluid[0]), before, 1e-12 * before);  // the same lattice, 8 spacings on

  SphSettings given = s;
  given.boundaryRegionSet = true;
  given.boundaryMin = {-0.5, -0.5, -0.5};
  given.boundaryMax = {0.5, 0.5, 0.5};
  SphBoundary<3> fixed;
  sampleBoundary<3>(colliders, fluid, given, fixed);
  EXPECT_TRUE(boundaryCoversFluid<3>(colliders, fluid, given, fixed));
}


// A particle that diverged and flew off (or sits at an infinite position) does not make the walls
// sample a region of billions of lattice points: they stay as they were. A scene's own region that
// large is an error naming the key.
TEST(SphBoundary, AFarParticleDoesNotGrowTheWallsBeyondTheLimit) {
  const SphSettings s = latticeSettings(0.05);
  const std::vector<Collider<3>> colliders = floorPlane();
  std::vector<Vec3> fluid = {Vec3{{0.025, 0.025, 0.025}}, Vec3{{0.225, 0.225, 0.225}}};
  SphBoundary<3> walls;
  sampleBoundary<3>(colliders, fluid, s, walls);
  const std::vector<Vec3> before = walls.x;
  const Vec3 lo = walls.regionLo, hi = walls.regionHi;
  for (const double far : {1e7, std::numeric_limits<double>::infinity()}) {
    std::vector<Vec3> flown = fluid;
    flown.push_back(Vec3{{far, 0.0, 0.025}});
    EXPECT_FALSE(boundaryCoversFluid<3>(colliders, flown, s, walls));
    sampleBoundary<3>(colliders, flown, s, walls);
    EXPECT_EQ(walls.x.size(), before.size()) << far;
    EXPECT_EQ(walls.regionLo, lo);
    EXPECT_EQ(walls.regionHi, hi);
  }
  SphBoundary<3> none;
  sampleBoundary<3>(colliders, std::vector<Vec3>{Vec3{{1e9, 0.0, 0.0}}, Vec3{{-1e9, 0.0, 0.0}}}, s, none);
  EXPECT_TRUE(none.x.empty());
  EXPECT_TRUE(none.regionGrows);
  EXPECT_FALSE(boundaryCoversFluid<3>(colliders, fluid, s, none));  // a later sub-step samples again

  const std::string scene = std::string(MOLTEN_SOURCE_DIR) + "/scenes/lava_release_3d.json";
  const Result<Scene> huge = loadScene(scene, {"model.boundary_min=[-1000,-1000,-1]", "model.boundary_max=[1000,1000,1]"});
  ASSERT_FALSE(huge.ok());
  EXPECT_NE(huge.error().message.find("boundary_max"), std::string::npos) << huge.error().message;
  EXPECT_NE(huge.error().message.find("lattice points"), std::string::npos) << huge.error().message;
}

}  // namespace
}  // namespace molten
