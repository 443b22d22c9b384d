// Wall sampling of the SPH model (Akinci 2012 boundary particles): a box container's corners.
#include <gtest/gtest.h>

#include <cmath>
#include <set>
#include <tuple>

#include "models/sph.h"

namespace molten {
namespace {

// A box container with faces on the lattice is sampled as the lattice's own continuation outside
// it, corners included: around the corner (0, 0, 0) of a [0, 1]^3 tank, the samples with all
// three coordinates negative are exactly the layers^3 points (-(i + 1/2) a, -(j + 1/2) a,
// -(k + 1/2) a). Projected onto the rounded offset surfaces of the box's outside they were pulled
// towards the corner, and at 197k particles the 3D dam break's corner particles left the tank.
TEST(SphBoundary, BoxContainerCornersAreTheLatticeContinuation) {
  const double a = 0.05;
  SphSettings s;
  s.particleSpacing = a;
  s.radius = 2.0 * a;
  s.boundaryMargin = 0.2;
  Collider<3> tank;
  tank.shape = ColliderShape::Box;
  tank.inside = true;
  tank.point = Vec3{{0.5, 0.5, 0.5}};
  tank.halfExtents = Vec3{{0.5, 0.5, 0.5}};
  const std::vector<Collider<3>> colliders = {tank};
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

}  // namespace
}  // namespace molten
