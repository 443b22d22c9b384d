#include "models/clavet.h"

#include <algorithm>
#include <cmath>

#include "core/kernels.h"
#include "core/parallel.h"

namespace molten {
namespace {

/// Visits every particle once, in place. Serial: index order (the paper). Parallel: one colour of
/// cells at a time; cells of a colour share no neighbours, so their sweeps never touch the same
/// particle and the result does not depend on the thread count.
template <int D, class F>
void sweepInPlace(const NeighborGrid<D>& grid, ClavetExecution mode, std::size_t n, F&& visit) {
  if (mode == ClavetExecution::Serial) {
    for (std::uint32_t i = 0; i < n; ++i) visit(i);
    return;
  }
  for (int colour = 0; colour < NeighborGrid<D>::kColours; ++colour) {
    const auto cells = grid.cellsOfColour(colour);
    parallelFor(0, cells.size(), [&](std::size_t c) {
      for (std::uint32_t i : grid.particlesInCell(cells[c])) visit(i);
    }, 8);
  }
}

/// Share of a pair correction taken by particle a (mass-weighted so momentum is unchanged).
inline double share(double ma, double mb) { return mb / (ma + mb); }

}  // namespace

// Alg. 1 line 1: v_i += dt g.
template <int D>
void applyExternalForces(std::span<Vec<D>> v, const Vec<D>& g, double dt) {
  parallelFor(0, v.size(), [&](std::size_t i) { v[i] += g * dt; }, 4096);
}

// Alg. 5: radial viscosity impulses I = dt (1-q)(sigma u + beta u^2) n for approaching pairs.
template <int D>
void applyViscosity(ParticleSet<D>& p, const NeighborGrid<D>& grid, const ClavetSettings& s, double dt) {
  if (s.linearViscosity == 0.0 && s.quadraticViscosity == 0.0) return;
  auto x = p.positions();
  auto v = p.velocities();
  auto m = p.masses();
  const double h = s.radius;
  sweepInPlace(grid, s.execution, p.size(), [&](std::uint32_t i) {
    for (std::uint32_t j : grid.neighbors(i)) {
      if (j < i) continue;  // each pair once
      const Vec<D> rij = x[j] - x[i];
      const double r = norm(rij);
      if (r >= h || r <= 0.0) continue;
      const Vec<D> n = rij / r;
      const double u = dot(v[i] - v[j], n);
      const double impulse = viscosityImpulse(u, r / h, s.linearViscosity, s.quadraticViscosity, dt);
      if (impulse == 0.0) continue;
      const Vec<D> I = n * impulse;
      v[i] -= I * share(m[i], m[j]);
      v[j] += I * share(m[j], m[i]);
    }
  });
}

// Alg. 1 line 3: xprev_i = x_i; x_i += dt v_i.
template <int D>
void predictPositions(ParticleSet<D>& p, double dt) {
  auto x = p.positions();
  auto prev = p.previousPositions();
  auto v = p.velocities();
  parallelFor(0, p.size(), [&](std::size_t i) {
    prev[i] = x[i];
    x[i] += v[i] * dt;
  }, 4096);
}

// Alg. 2: double density relaxation, in place. D = dt^2 (P (1-q) + P_near (1-q)^2) n.
template <int D>
void doubleDensityRelaxation(ParticleSet<D>& p, const NeighborGrid<D>& grid, const ClavetSettings& s,
                             double dt) {
  auto x = p.positions();
  auto m = p.masses();
  const double h = s.radius, dt2 = dt * dt;
  sweepInPlace(grid, s.execution, p.size(), [&](std::uint32_t i) {
    const auto nbrs = grid.neighbors(i);
    double rho = 0.0, rhoNear = 0.0;
    for (std::uint32_t j : nbrs) {
      const double q = norm(x[j] - x[i]) / h;
      if (q >= 1.0) continue;
      rho += clavetDensityWeight(q);
      rhoNear += clavetNearDensityWeight(q);
    }
    const double P = s.stiffness * (rho - s.restDensity);
    const double Pnear = s.nearStiffness * rhoNear;
    Vec<D> dx{};
    for (std::uint32_t j : nbrs) {
      const Vec<D> rij = x[j] - x[i];
      const double r = norm(rij);
      const double q = r / h;
      if (q >= 1.0 || r <= 0.0) continue;
      const Vec<D> Dij = rij * (dt2 * (P * (1.0 - q) + Pnear * (1.0 - q) * (1.0 - q)) / r);
      x[j] += Dij * share(m[j], m[i]);
      dx -= Dij * share(m[i], m[j]);
    }
    x[i] += dx;
  });
}

template <int D>
void resolveCollisions(ParticleSet<D>& p, std::span<const Collider<D>> colliders, double margin, double dt) {
  if (colliders.empty()) return;
  auto x = p.positions();
  auto prev = p.previousPositions();
  parallelFor(0, p.size(), [&](std::size_t i) {
    for (const Collider<D>& body : colliders) {
      const double d = body.distance(x[i]) - margin;
      if (d >= 0.0 && (body.stickiness <= 0.0 || d >= body.stickDistance)) continue;
      const Vec<D> N = body.outwardNormal(x[i]);
      if (d < 0.0) {
        // Sec. 6: zero restitution with friction, relative to the body: remove vn + mu vt of an
        // approaching particle, then project it out of the body.
        const Vec<D> rel = (x[i] - prev[i]) / dt - body.velocity;
        const double vn = dot(rel, N);
        if (vn < 0.0) {
          const Vec<D> normalPart = N * vn;
          const Vec<D> tangentPart = rel - normalPart;
          x[i] -= (normalPart + tangentPart * body.friction) * dt;
        }
        const double depth = body.distance(x[i]) - margin;
        if (depth < 0.0) x[i] -= N * depth;
      } else if (body.stickiness > 0.0) {
        // Sec. 6 stickiness: I = -dt k_stick d (1 - d/d_stick) N, towards the surface.
        const double impulse = dt * body.stickiness * d * (1.0 - d / body.stickDistance);
        x[i] -= N * (impulse * dt);
      }
    }
  }, 1024);
}

// Alg. 1 line 8: v_i = (x_i - xprev_i) / dt.
template <int D>
void velocitiesFromPositions(ParticleSet<D>& p, double dt) {
  auto x = p.positions();
  auto prev = p.previousPositions();
  auto v = p.velocities();
  parallelFor(0, p.size(), [&](std::size_t i) { v[i] = (x[i] - prev[i]) / dt; }, 4096);
}

template <int D>
StepReport ClavetModel<D>::step(ParticleSet<D>& particles, std::span<const Collider<D>> colliders,
                                const Vec<D>& gravity, double dt) {
  const ClavetSettings& s = settings_;
  applyExternalForces<D>(particles.velocities(), gravity, dt);
  grid_.build(particles.positions(), s.radius);
  applyViscosity(particles, grid_, s, dt);
  predictPositions(particles, dt);
  grid_.build(particles.positions(), s.radius);  // Alg. 1: neighbours of the predicted positions
  if (s.springs) {
    adjustSprings(particles, grid_, s, dt);
    applySpringDisplacements(particles, s, dt, springDisplacement_);
  }
  doubleDensityRelaxation(particles, grid_, s, dt);
  resolveCollisions<D>(particles, colliders, s.collisionMargin, dt);
  velocitiesFromPositions(particles, dt);

  StepReport report;
  report.dt = dt;
  report.particles = particles.size();
  report.meanNeighbors = particles.empty() ? 0.0 : double(grid_.totalNeighbors()) / double(particles.size());
  auto v = particles.velocities();
  auto x = particles.positions();
  double top = 0.0;
  bool finite = true;
  for (std::size_t i = 0; i < particles.size(); ++i) {
    const double s2 = squaredNorm(v[i]);
    finite = finite && std::isfinite(s2) && isFinite(x[i]);
    top = std::max(top, s2);
  }
  report.maxSpeed = std::sqrt(top);
  report.finite = finite;
  return report;
}

double latticeRestDensity(int dimension, double spacing, double radius) {
  const int reach = int(std::ceil(radius / spacing)) + 1;
  double rho = 0.0;
  for (int a = -reach; a <= reach; ++a)
    for (int b = -reach; b <= reach; ++b)
      for (int c = (dimension == 3 ? -reach : 0); c <= (dimension == 3 ? reach : 0); ++c) {
        if (a == 0 && b == 0 && c == 0) continue;
        const double q = spacing * std::sqrt(double(a * a + b * b + c * c)) / radius;
        if (q < 1.0) rho += clavetDensityWeight(q);
      }
  return rho;
}

#define MOLTEN_INSTANTIATE_CLAVET(D)                                                              \
  template void applyExternalForces<D>(std::span<Vec<D>>, const Vec<D>&, double);                 \
  template void applyViscosity<D>(ParticleSet<D>&, const NeighborGrid<D>&, const ClavetSettings&, \
                                  double);                                                        \
  template void predictPositions<D>(ParticleSet<D>&, double);                                     \
  template void doubleDensityRelaxation<D>(ParticleSet<D>&, const NeighborGrid<D>&,               \
                                           const ClavetSettings&, double);                        \
  template void resolveCollisions<D>(ParticleSet<D>&, std::span<const Collider<D>>, double,       \
                                     double);                                                     \
  template void velocitiesFromPositions<D>(ParticleSet<D>&, double);                              \
  template class ClavetModel<D>;

MOLTEN_INSTANTIATE_CLAVET(2)
MOLTEN_INSTANTIATE_CLAVET(3)

}  // namespace molten
