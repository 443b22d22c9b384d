#pragma once
// A ball of particles on a cubic lattice with known attribute fields, for the meshing and VDB
// point cache tests.
#include <cmath>
#include <cstdint>
#include <vector>

#include "io/ply.h"

namespace molten::testing {

/// Lattice points (spacing s, one at the centre) inside a ball of the given radius, with
/// v = (y, -x, 0.5) (a rotation plus a drift), age = 1 + |x| / radius (s) and temperature =
/// 1300 + 200 z / radius (K), ids 0..n-1 in lattice order.
inline ParticleFrame latticeBall(double radius, double s, std::array<double, 3> centre = {0.0, 0.0, 0.0}) {
  ParticleFrame f;
  for (const char* n : {"x", "y", "z", "vx", "vy", "vz", "age"}) f.columns.push_back({n, false, {}, {}});
  f.columns.push_back({"id", true, {}, {}});
  f.columns.push_back({"temperature", false, {}, {}});
  const int n = int(std::ceil(radius / s));
  for (int i = -n; i <= n; ++i)
    for (int j = -n; j <= n; ++j)
      for (int k = -n; k <= n; ++k) {
        const double x = i * s, y = j * s, z = k * s, r = std::sqrt(x * x + y * y + z * z);
        if (r > radius) continue;
        const double values[] = {centre[0] + x, centre[1] + y, centre[2] + z, y, -x, 0.5, 1.0 + r / radius};
        for (int c = 0; c < 7; ++c) f.columns[std::size_t(c)].values.push_back(float(values[c]));
        f.columns[7].ids.push_back(std::uint32_t(f.count));
        f.columns[8].values.push_back(float(1300.0 + 200.0 * z / radius));
        ++f.count;
      }
  return f;
}

}  // namespace molten::testing
