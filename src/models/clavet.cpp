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
#include "core/simd.h"

#if defined(__x86_64__) && defined(__GNUC__)
#include <immintrin.h>
#endif

namespace molten {
namespace {

/// Visits every particle once, in place. Serial: index order (the paper). Parallel: one colour of
/// cell blocks at a time; blocks of a colour share no neighbours, so their sweeps never touch the
/// same particle and the result does not depend on the thread count. Each task owns one Scratch.
template <class Scratch, int D, class F>
void sweepInPlace(const NeighborGrid<D>& grid, ClavetExecution mode, std::size_t n, F&& visit) {
  if (mode == ClavetExecution::Serial) {
    Scratch scratch{};
    for (std::uint32_t i = 0; i < n; ++i) visit(i, scratch);
    return;
  }
  for (int colour = 0; colour < NeighborGrid<D>::kColours; ++colour) {
    const auto blocks = grid.blocksOfColour(colour);
    parallelFor(0, blocks.size(), [&](std::size_t b) {
      Scratch scratch{};
      for (std::uint32_t cell : grid.cellsInBlock(blocks[b]))
        for (std::uint32_t i : grid.particlesInCell(cell)) visit(i, scratch);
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
/// With one mass for all particles share() is exactly 0.5 (m / (m + m) is exact in binary floating
/// point), so the per-pair mass loads and division are skipped.
struct PairShares {
  std::span<const double> m;
  std::span<const float> state;
  bool equalMasses;
  PairShares(std::span<const double> masses, std::span<const float> states)
      : m(masses), state(states),
        equalMasses(masses.empty() ||
                    parallelReduce(masses.size(), true, [&](std::size_t i) { return masses[i] == masses[0]; },
                                   [](bool a, bool b) { return a && b; })) {}
  double operator()(std::uint32_t a, std::uint32_t b) const {
    if (!state.empty() && (state[a] >= 0.5f) != (state[b] >= 0.5f)) return state[a] >= 0.5f ? 0.0 : 1.0;
    return equalMasses ? 0.5 : share(m[a], m[b]);
  }
};

/// A visit's neighbours within h, as arrays (per-task scratch of a sweep): the square roots and
/// divisions of all its pairs then run two at a time, off the in-place update's critical path.
struct CloseSet {
  std::vector<std::uint32_t> j;
  std::vector<double> r, q, len, inv;
  void fit(std::size_t m) {
    if (j.size() >= m) return;
    j.resize(m);
    for (auto* a : {&r, &q, &len, &inv}) a->resize(m);
  }
};

// Vector square roots and divisions are correctly rounded, like the scalar ones: the same bits at
// any width. Each helper has a baseline body (SSE2, two lanes) and an AVX one (four lanes) chosen
// at run time (simd::avx2()).
#if defined(__x86_64__) && defined(__GNUC__)
#define MOLTEN_AVX_ROOTS 1
/// r[k] = sqrt(r[k]) and a[k] = r[k] / h (h > 0), or a[k] = 1 / r[k] (h = 0), for k < n.
__attribute__((target("avx2"))) std::size_t rootsAvx(double* __restrict r, double* __restrict a, std::size_t n,
                                                     double h) {
  const __m256d hv = _mm256_set1_pd(h), one = _mm256_set1_pd(1.0);
  std::size_t k = 0;
  for (; k + 4 <= n; k += 4) {
    const __m256d root = _mm256_sqrt_pd(_mm256_loadu_pd(r + k));
    _mm256_storeu_pd(r + k, root);
    _mm256_storeu_pd(a + k, h > 0.0 ? _mm256_div_pd(root, hv) : _mm256_div_pd(one, root));
  }
  return k;
}
#endif

inline void roots(double* __restrict r, double* __restrict a, std::size_t n, double h) {
  std::size_t k = 0;
#ifdef MOLTEN_AVX_ROOTS
  if (n >= 4 && simd::avx2()) k = rootsAvx(r, a, n, h);
#endif
#if defined(__SSE2__)
  const __m128d hv = _mm_set1_pd(h), one = _mm_set1_pd(1.0);
  for (; k + 2 <= n; k += 2) {
    const __m128d root = _mm_sqrt_pd(_mm_loadu_pd(r + k));
    _mm_storeu_pd(r + k, root);
    _mm_storeu_pd(a + k, h > 0.0 ? _mm_div_pd(root, hv) : _mm_div_pd(one, root));
  }
#endif
  for (; k < n; ++k) {
    r[k] = std::sqrt(r[k]);
    a[k] = h > 0.0 ? r[k] / h : 1.0 / r[k];
  }
}

/// r[k] = sqrt(r[k]) and q[k] = r[k] / h for k < n (h > 0).
inline void rootsAndRatios(double* __restrict r, double* __restrict q, std::size_t n, double h) { roots(r, q, n, h); }
/// len[k] = sqrt(len[k]) and inv[k] = 1 / len[k] for k < n.
inline void rootsAndInverses(double* __restrict len, double* __restrict inv, std::size_t n) { roots(len, inv, n, 0.0); }

/// inv[k] = 1 / r[k] for k < n.
inline void inverses(const double* __restrict r, double* __restrict inv, std::size_t n) {
  std::size_t k = 0;
#if defined(__SSE2__)
  const __m128d one = _mm_set1_pd(1.0);
  for (; k + 2 <= n; k += 2) _mm_storeu_pd(inv + k, _mm_div_pd(one, _mm_loadu_pd(r + k)));
#endif
  for (; k < n; ++k) inv[k] = 1.0 / r[k];
}

}  // namespace

// Alg. 1 line 1: v_i += dt g.
template <int D>
void applyExternalForces(std::span<Vec<D>> v, const Vec<D>& g, double dt) {
  parallelFor(0, v.size(), [&](std::size_t i) { v[i] += g * dt; }, 4096);
}

// Alg. 5: radial viscosity impulses I = dt (1-q)(sigma u + beta u^2) n for approaching pairs.
// Each pair once, at its lower index: the half list j > i where the grid has one.
template <int D>
void applyViscosity(ParticleSet<D>& p, const NeighborGrid<D>& grid, const ClavetSettings& s, double dt) {
  const auto sigma = std::as_const(p).attribute("clavet_linear_viscosity");
  const auto beta = std::as_const(p).attribute("clavet_quadratic_viscosity");
  const auto state = std::as_const(p).attribute(kState);
  if (s.linearViscosity == 0.0 && s.quadraticViscosity == 0.0 && sigma.empty() && beta.empty()) return;
  const auto x = std::as_const(p).positions();
  auto v = p.velocities();
  const PairShares pairShare(std::as_const(p).masses(), state);
  const double h = s.radius, h2 = h * h, linear = s.linearViscosity, quadratic = s.quadraticViscosity;
  const bool halfLists = grid.listOrder() == NeighborGrid<D>::ListOrder::HigherFirst;
  sweepInPlace<CloseSet>(grid, s.execution, p.size(), [&, h, h2, linear, quadratic, dt](std::uint32_t i, CloseSet& c) {
    // Locals: the v_j stores could alias anything a reference reaches, so what the loops read
    // lives in registers (v_i too: no j is i, so it is written back once at the end).
    const Vec<D>* __restrict xs = x.data();
    Vec<D>* __restrict vs = v.data();
    const auto list = halfLists ? grid.neighborsAbove(i) : grid.neighbors(i);
    c.fit(list.size());
    std::uint32_t* __restrict J = c.j.data();
    double *__restrict R = c.r.data(), *__restrict Q = c.q.data(), *__restrict inv = c.inv.data();
    const Vec<D> xi = xs[i];
    std::size_t count = 0;
    // Branch-free (& where || would compile to a branch): the pairs (j > i) closer than h, in order.
    for (std::uint32_t j : list) {
      const double r2 = squaredNorm(xs[j] - xi);
      J[count] = j;
      R[count] = r2;
      count += std::size_t(j > i) & std::size_t(!(r2 >= h2)) & std::size_t(!(r2 <= 0.0));
    }
    rootsAndRatios(R, Q, count, h);
    inverses(R, inv, count);
    Vec<D> vi = vs[i];
    for (std::size_t k = 0; k < count; ++k) {
      const std::uint32_t j = J[k];
      const Vec<D> n = (xs[j] - xi) * inv[k];  // rij / r
      const double u = dot(vi - vs[j], n);
      if (u <= 0.0) continue;  // separating: no impulse (viscosityImpulse returns 0)
      const double impulse = viscosityImpulse(u, Q[k], pairCoefficient(sigma, linear, i, j),
                                              pairCoefficient(beta, quadratic, i, j), dt);
      if (impulse == 0.0) continue;
      const Vec<D> I = n * impulse;
      const double wi = pairShare(i, j);
      vi -= I * wi;
      vs[j] += I * (1.0 - wi);
    }
    vs[i] = vi;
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
  const PairShares pairShare(std::as_const(p).masses(), std::as_const(p).attribute(kState));
  const double h = s.radius, h2 = h * h, dt2 = dt * dt, stiffness = s.stiffness, kNear = s.nearStiffness,
               rho0 = s.restDensity;
  sweepInPlace<CloseSet>(grid, s.execution, p.size(), [&, h, h2, dt2, stiffness, kNear, rho0](std::uint32_t i, CloseSet& c) {
    // The close set is kept for the displacement loop: within particle i's visit only x_j of the
    // neighbour being displaced changes, so q_ij is the same in both loops of Alg. 2.
    const auto list = grid.neighbors(i);
    c.fit(list.size());
    // Locals, as in applyViscosity: the x_j stores would otherwise reload what references reach.
    Vec<D>* __restrict xs = x.data();
    const Vec<D>* __restrict prevs = prev.data();
    std::uint32_t* __restrict J = c.j.data();
    double *__restrict R = c.r.data(), *__restrict Q = c.q.data();
    double *__restrict len = c.len.data(), *__restrict inv = c.inv.data();
    const Vec<D> xi = xs[i];  // no j is i: x_i changes only at the end of the visit
    std::size_t count = 0;
    // Branch-free (& where || would compile to a branch): the neighbours closer than h, in order.
    for (std::uint32_t j : list) {
      const double r2 = squaredNorm(xs[j] - xi);
      J[count] = j;
      R[count] = r2;
      count += std::size_t(!(r2 >= h2)) & std::size_t(!(r2 <= 0.0));
    }
    rootsAndRatios(R, Q, count, h);
    double rho = 0.0, rhoNear = 0.0;
    for (std::size_t e = 0; e < count; ++e) {
      rho += clavetDensityWeight(Q[e]);
      rhoNear += clavetNearDensityWeight(Q[e]);
    }
    const double P = stiffness * (rho - rho0);
    const double Pnear = kNear * rhoNear;
    const Vec<D> prevI = prevs[i];
    for (std::size_t e = 0; e < count; ++e) len[e] = squaredNorm(prevs[J[e]] - prevI);
    rootsAndInverses(len, inv, count);
    Vec<D> dx{};
    for (std::size_t e = 0; e < count; ++e) {
      const std::uint32_t j = J[e];
      const double q = Q[e];
      // pairDirection with the roots and inverses precomputed: (prev_j - prev_i) / |...|, or the
      // current line for coincident start positions.
      const Vec<D> n = len[e] > 1e-9 * R[e] ? (prevs[j] - prevI) * inv[e] : (xs[j] - xi) / R[e];
      const Vec<D> Dij = n * (dt2 * (P * (1.0 - q) + Pnear * (1.0 - q) * (1.0 - q)));
      const double wi = pairShare(i, j);
      xs[j] += Dij * (1.0 - wi);
      dx -= Dij * wi;
    }
    xs[i] = xi + dx;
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
  grid_.build(x, h + skin, NeighborGrid<D>::kAllPoints, NeighborGrid<D>::ListOrder::HigherFirst);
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

namespace {

/// Sum of (1 - q)^power over the neighbours of an ideal lattice's interior point (self excluded).
double latticeKernelSum(int dimension, double spacing, double radius, int power) {
  const double ratio = radius / spacing;
  // The lattice sum costs (2 reach)^dimension terms, a hang when radius >> spacing; far before
  // that it has converged to its continuum limit, the integral of (1 - r/h)^p over the support
  // per lattice cell, 8 pi/((p+1)(p+2)(p+3)) (h/s)^3 in 3D and 2 pi/((p+1)(p+2)) (h/s)^2 in 2D
  // (p = 2: 2 pi/15 and pi/6), less the particle's own weight 1 (docs/reliability.md gives the
  // agreement at the switch).
  const double exactReach = dimension == 3 ? 64.0 : 1024.0;
  if (!(ratio <= exactReach)) {
    const double p = power;
    const double integral = dimension == 3 ? 8.0 * std::numbers::pi / ((p + 1) * (p + 2) * (p + 3)) * ratio * ratio * ratio
                                           : 2.0 * std::numbers::pi / ((p + 1) * (p + 2)) * ratio * ratio;
    return integral - 1.0;
  }
  double sum = 0.0;
  const auto add = [&](int a, int b, int c) {
    if (a == 0 && b == 0 && c == 0) return;
    const double q = spacing * std::sqrt(double(a) * a + double(b) * b + double(c) * c) / radius;
    if (q < 1.0) sum += power == 2 ? clavetDensityWeight(q) : clavetNearDensityWeight(q);
  };
  const int reach = int(std::ceil(ratio)) + 1;
  if (dimension == 3) forEachLatticeNode<3>(reach, add);
  else forEachLatticeNode<2>(reach, add);
  return sum;
}

}  // namespace

double latticeRestDensity(int dimension, double spacing, double radius) {
  return latticeKernelSum(dimension, spacing, radius, 2);
}

double latticeNearDensity(int dimension, double spacing, double radius) {
  return latticeKernelSum(dimension, spacing, radius, 3);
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
