#include "models/clavet.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <utility>

#include "core/attributes.h"
#include "core/kernels.h"
#include "core/lattice.h"
#include "core/parallel.h"

namespace molten {
namespace {

/// Visits every particle once, in place. Serial: index order (the paper). Parallel: one colour of
/// cell blocks at a time; blocks of a colour share no neighbours, so their sweeps never touch the
/// same particle and the result does not depend on the thread count.
template <int D, class F>
void sweepInPlace(const NeighborGrid<D>& grid, ClavetExecution mode, std::size_t n, F&& visit) {
  if (mode == ClavetExecution::Serial) {
    for (std::uint32_t i = 0; i < n; ++i) visit(i);
    return;
  }
  for (int colour = 0; colour < NeighborGrid<D>::kColours; ++colour) {
    const auto blocks = grid.blocksOfColour(colour);
    parallelFor(0, blocks.size(), [&](std::size_t b) {
      for (std::uint32_t cell : grid.cellsInBlock(blocks[b]))
        for (std::uint32_t i : grid.particlesInCell(cell)) visit(i);
    }, 1);
  }
}

/// Share of a pair correction taken by particle a (mass-weighted so momentum is unchanged):
/// a moves by m_b/(m_a+m_b) of it, b by the rest.
inline double share(double ma, double mb) { return mb / (ma + mb); }

// Thermal coupling (docs/thermal.md): attribute names are the shared contract: "state" (0 molten, 1 solid) and the coefficient curves'
// "clavet_linear_viscosity" / "clavet_quadratic_viscosity" (written by material/thermal_stage;
// pairCoefficient() in clavet.h).

/// share() with solids as infinite mass: a solid particle takes no part of a pair correction.
inline double pairShare(std::span<const double> m, std::span<const float> state, std::uint32_t a,
                        std::uint32_t b) {
  if (!state.empty() && (state[a] >= 0.5f) != (state[b] >= 0.5f)) return state[a] >= 0.5f ? 0.0 : 1.0;
  return share(m[a], m[b]);
}

}  // namespace

// Alg. 1 line 1: v_i += dt g.
template <int D>
void applyExternalForces(std::span<Vec<D>> v, const Vec<D>& g, double dt) {
  parallelFor(0, v.size(), [&](std::size_t i) { v[i] += g * dt; }, 4096);
}

// Alg. 5: radial viscosity impulses I = dt (1-q)(sigma u + beta u^2) n for approaching pairs.
template <int D>
void applyViscosity(ParticleSet<D>& p, const NeighborGrid<D>& grid, const ClavetSettings& s, double dt) {
  const auto sigma = std::as_const(p).attribute("clavet_linear_viscosity");
  const auto beta = std::as_const(p).attribute("clavet_quadratic_viscosity");
  const auto state = std::as_const(p).attribute(kState);
  if (s.linearViscosity == 0.0 && s.quadraticViscosity == 0.0 && sigma.empty() && beta.empty()) return;
  auto x = p.positions();
  auto v = p.velocities();
  const auto m = std::as_const(p).masses();
  const double h = s.radius;
  sweepInPlace(grid, s.execution, p.size(), [&](std::uint32_t i) {
    for (std::uint32_t j : grid.neighbors(i)) {
      if (j < i) continue;  // each pair once
      const Vec<D> rij = x[j] - x[i];
      const double r2 = squaredNorm(rij);
      if (r2 >= h * h || r2 <= 0.0) continue;
      const double r = std::sqrt(r2);
      const Vec<D> n = rij / r;
      const double u = dot(v[i] - v[j], n);
      const double impulse = viscosityImpulse(u, r / h, pairCoefficient(sigma, s.linearViscosity, i, j),
                                              pairCoefficient(beta, s.quadraticViscosity, i, j), dt);
      if (impulse == 0.0) continue;
      const Vec<D> I = n * impulse;
      const double wi = pairShare(m, state, i, j);
      v[i] -= I * wi;
      v[j] += I * (1.0 - wi);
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
  const auto prev = p.previousPositions();
  const auto m = std::as_const(p).masses();
  const auto state = std::as_const(p).attribute(kState);
  const double h = s.radius, dt2 = dt * dt;
  sweepInPlace(grid, s.execution, p.size(), [&](std::uint32_t i) {
    // q of each neighbour, kept for the displacement loop: within particle i's visit only x_j of
    // the neighbour being displaced changes, so q_ij is the same in both loops of Alg. 2.
    thread_local std::vector<std::pair<std::uint32_t, double>> close;
    close.clear();
    double rho = 0.0, rhoNear = 0.0;
    for (std::uint32_t j : grid.neighbors(i)) {
      const double r2 = squaredNorm(x[j] - x[i]);
      if (r2 >= h * h || r2 <= 0.0) continue;
      const double r = std::sqrt(r2);
      const double q = r / h;
      close.emplace_back(j, r);
      rho += clavetDensityWeight(q);
      rhoNear += clavetNearDensityWeight(q);
    }
    const double P = s.stiffness * (rho - s.restDensity);
    const double Pnear = s.nearStiffness * rhoNear;
    Vec<D> dx{};
    for (const auto& [j, r] : close) {
      const double q = r / h;
      const Vec<D> Dij = pairDirection(prev[i], prev[j], x[j] - x[i], r) *
                         (dt2 * (P * (1.0 - q) + Pnear * (1.0 - q) * (1.0 - q)));
      const double wi = pairShare(m, state, i, j);
      x[j] += Dij * (1.0 - wi);
      dx -= Dij * wi;
    }
    x[i] += dx;
  });
}

// Sec. 6, in position form: zero restitution with friction. A particle inside a body is projected
// to its surface (this removes the approaching normal motion: it arrives and stops); friction then
// removes mu of its tangential displacement relative to the body (mu = 0 slip, 1 no-slip).
// Applying the paper's impulse -(vn + mu vt) dt to the position instead would leave the particle
// where it started along the normal: a gap of up to |v| dt above the surface after every impact.
template <int D>
void resolveCollisions(ParticleSet<D>& p, std::span<const Collider<D>> colliders, double margin, double dt) {
  if (colliders.empty()) return;
  constexpr int kProjectionPasses = 4;  // corners and creases need one pass per face
  constexpr std::size_t kMaxContacts = 8;
  auto x = p.positions();
  auto prev = p.previousPositions();
  parallelFor(0, p.size(), [&](std::size_t i) {
    std::size_t contact[kMaxContacts];
    Vec<D> contactNormal[kMaxContacts];
    std::size_t contacts = 0;
    for (int pass = 0; pass < kProjectionPasses; ++pass) {
      bool inside = false;
      for (std::size_t b = 0; b < colliders.size(); ++b) {
        const std::optional<Vec<D>> N = pushOut(colliders[b], x[i], margin);
        if (!N) continue;
        inside = true;
        if (contacts < kMaxContacts) {
          contact[contacts] = b;
          contactNormal[contacts++] = *N;
        }
      }
      if (!inside) break;
    }
    for (std::size_t c = 0; c < contacts; ++c) {
      const Collider<D>& body = colliders[contact[c]];
      // Relative to the body's material point at the contact (translation and rotation).
      const Vec<D> step = x[i] - prev[i] - body.velocityAt(x[i]) * dt;
      x[i] -= (step - contactNormal[c] * dot(step, contactNormal[c])) * body.friction;
    }
    for (const Collider<D>& body : colliders) {
      if (body.stickiness <= 0.0) continue;
      // Stickiness: I = -dt k_stick d (1 - d/d_stick) N, towards the surface.
      const double d = body.distance(x[i]) - margin;
      if (d <= 0.0 || d >= body.stickDistance) continue;
      const double impulse = dt * body.stickiness * d * (1.0 - d / body.stickDistance);
      x[i] -= body.outwardNormal(x[i]) * (impulse * dt);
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

// Verlet lists: the grid lists all pairs closer than h (1 + skin) at build time. While no particle
// has moved more than skin h / 2 since, every pair closer than h now is in them (sub-steps filter
// q < 1 exactly), so the lists are reused; otherwise, or after any add/remove/reorder, rebuild.
template <int D>
void ClavetModel<D>::updateNeighbors(const ParticleSet<D>& particles) {
  const double h = settings_.radius, skin = settings_.neighborSkin * h;
  const auto x = particles.positions();
  bool stale = particles.layoutVersion() != builtVersion_ || builtAt_.size() != x.size();
  if (!stale) {
    const double limit2 = 0.25 * skin * skin;
    const double moved = parallelSum<double>(x.size(), 0.0, [&](std::size_t i) {
      return squaredNorm(x[i] - builtAt_[i]) > limit2 ? 1.0 : 0.0;
    });
    stale = moved > 0.0;
  }
  if (!stale) return;
  grid_.build(x, h + skin);
  builtAt_.assign(x.begin(), x.end());
  builtVersion_ = particles.layoutVersion();
  ++builds_;
}

template <int D>
StepReport ClavetModel<D>::step(ParticleSet<D>& particles, std::span<const Collider<D>> colliders,
                                const Vec<D>& gravity, double dt) {
  const ClavetSettings& s = settings_;
  const long buildsBefore = builds_;
  applyExternalForces<D>(particles.velocities(), gravity, dt);
  updateNeighbors(particles);
  applyViscosity(particles, grid_, s, dt);
  predictPositions(particles, dt);
  updateNeighbors(particles);  // Alg. 1: neighbours of the predicted positions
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
  const auto v = particles.velocities();
  const auto x = particles.positions();
  const double top = maxSpeedSquared<D>(v, x);
  // A particle that jumps more than 10 interaction radii in one step is a blow-up, not a flow.
  const bool finite = std::isfinite(top) && std::sqrt(top) * dt < 10.0 * s.radius;
  report.maxSpeed = std::sqrt(top);
  report.neighborBuilds = int(builds_ - buildsBefore);
  report.finite = finite;
  return report;
}

double latticeRestDensity(int dimension, double spacing, double radius) {
  const double ratio = radius / spacing;
  // The lattice sum costs (2 reach)^dimension terms, a hang when radius >> spacing; far before
  // that it has converged to its continuum limit, the integral of (1 - r/h)^2 over the support
  // per lattice cell, 2 pi/15 (h/s)^3 in 3D and pi/6 (h/s)^2 in 2D, less the particle's own
  // weight 1 (docs/reliability.md gives the agreement at the switch).
  const double exactReach = dimension == 3 ? 64.0 : 1024.0;
  if (!(ratio <= exactReach)) {
    const double integral = dimension == 3 ? 2.0 * std::numbers::pi / 15.0 * ratio * ratio * ratio
                                           : std::numbers::pi / 6.0 * ratio * ratio;
    return integral - 1.0;
  }
  double rho = 0.0;
  const auto add = [&](int a, int b, int c) {
    if (a == 0 && b == 0 && c == 0) return;
    const double q = spacing * std::sqrt(double(a) * a + double(b) * b + double(c) * c) / radius;
    if (q < 1.0) rho += clavetDensityWeight(q);
  };
  const int reach = int(std::ceil(ratio)) + 1;
  if (dimension == 3) forEachLatticeNode<3>(reach, add);
  else forEachLatticeNode<2>(reach, add);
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
