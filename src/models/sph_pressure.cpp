// DFSPH pressure solves (Bender & Koschier 2017, "Divergence-free SPH for incompressible and
// viscous fluids", IEEE TVCG 23(3)), in densities normalised by rho0 and lattice-corrected rest
// volumes V_j = m_j / (rho0 c). Boundary particles (Akinci 2012) add V_b W_ib to the density and
// take the pressure of the fluid particle they meet (kappa_b = kappa_i, BK17 Sec. 5).
#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#if !defined(__x86_64__) && defined(__SSE2__)
#include <emmintrin.h>
#endif

#include "core/parallel.h"
#include "core/simd.h"
#include "models/sph.h"
#include "models/sph_simd.h"

namespace molten {
namespace {

template <int D>
double neighbourVolume(const SphPairs<D>& pairs, const SphBoundary<D>& boundary, const SphScratch<D>& s,
                       std::uint32_t k) {
  const std::uint32_t j = pairs.j(k);
  return pairs.isBoundary(k) ? boundary.volume[j - pairs.fluidCount] : s.volume[j];
}

/// V_j gradW_ij of a fluid pair.
template <int D>
Vec<D> pairGradient(const SphPairs<D>& pairs, const SphScratch<D>& s, std::uint32_t k) {
  return pairs.pair[k].gradient() * s.volume[pairs.j(k)];
}

/// Drho_i/Dt / rho0 = sum_j V_j (v_i - v_j) . gradW_ij (BK17 eq. 9), boundary v_j = the collider's:
/// the fluid pairs from the pair list, the boundary pairs folded into G_i . v_i - c_i.
template <int D>
double densityRate(const SphPairs<D>& pairs, const SphScratch<D>& s, std::span<const Vec<D>> v, std::uint32_t i) {
  double rate = dot(v[i], s.wallGradient(pairs, i)) - s.wallVelocityRate(pairs, i);
  for (std::uint32_t k = pairs.begin(i); k < pairs.fluidEndOf(i); ++k)
    rate += dot(pairGradient<D>(pairs, s, k), v[i] - v[pairs.j(k)]);
  return rate;
}

/// v_i -= dt sum_j V_j (kappa_i + kappa_j) gradW_ij (BK17 Alg. 2 line 8, Alg. 3 line 9); boundary
/// particles take the fluid particle's kappa once (kappa_b = 0 in the sum, Akinci boundaries).
template <int D>
void applyPressure(const SphPairs<D>& pairs, const SphScratch<D>& s, std::span<const double> kappa,
                   std::span<Vec<D>> v, double dt) {
  parallelFor(0, pairs.fluidCount, [&](std::size_t i) {
    Vec<D> dv = s.wallGradient(pairs, std::uint32_t(i)) * kappa[i];
    for (std::uint32_t k = pairs.begin(std::uint32_t(i)); k < pairs.fluidEndOf(std::uint32_t(i)); ++k)
      dv += pairGradient<D>(pairs, s, k) * (kappa[i] + kappa[pairs.j(k)]);
    v[i] -= dv * dt;
  }, 512);
}

}  // namespace

// BK17 eq. 6 and the factor alpha_i (eq. 11) in volume form: denominator
// |sum_j V_j gradW_ij|^2 + sum_{fluid j} V_i V_j |gradW_ij|^2. Also stores, per particle with
// wall pairs, the boundary sums G_i = sum_b V_b gradW_ib and c_i = sum_b V_b gradW_ib . v_b.
template <int D>
void computeDensities(const SphPairs<D>& pairs, const SphBoundary<D>& boundary, SphScratch<D>& s) {
  const std::size_t n = pairs.fluidCount;
  s.pressureDenominator.resize(n);
  s.boundaryGradient.resize(pairs.walled);
  s.boundaryRate.resize(pairs.walled);
  const bool movingWalls = s.boundaryVelocity.size() == boundary.x.size();
  parallelFor(0, n, [&](std::size_t i) {
    double self = 0.0, wallRate = 0.0;
    Vec<D> sum{}, wall{};
    for (std::uint32_t k = pairs.begin(std::uint32_t(i)); k < pairs.end(std::uint32_t(i)); ++k) {
      const double V = neighbourVolume(pairs, boundary, s, k);
      const Vec<D> gradient = pairs.pair[k].gradient();
      const Vec<D> g = gradient * V;
      sum += g;
      if (!pairs.isBoundary(k)) {
        self += s.volume[i] * V * squaredNorm(gradient);
      } else {
        wall += g;
        if (movingWalls) wallRate += dot(g, s.boundaryVelocity[pairs.j(k) - pairs.fluidCount]);
      }
    }
    s.pressureDenominator[i] = squaredNorm(sum) + self;
    if (const std::uint32_t b = pairs.wallIndex[i]; b != SphPairs<D>::kNoWalls) {
      s.boundaryGradient[b] = wall;
      s.boundaryRate[b] = wallRate;
    }
  }, 512);
}

// Jacobi iterations of BK17 Alg. 3 (constant density: e_i = rho*_i - 1 with rho*_i = rho_i + dt
// Drho/Dt) or Alg. 2 (divergence: e_i = dt Drho/Dt). Only compression is corrected (free surface).
// kappa_i = e_i / (dt^2 denominator_i); v_i -= dt sum_j V_j (kappa_i + kappa_j) gradW_ij.
// Warm start (BK17 Sec. 4.4): the previous sub-step's summed kappa, in its step-size independent
// form, is applied first. The density kappa is a pressure over rho^2 (it balances g whatever dt);
// the divergence kappa removes a rate, so kappa dt is invariant.
// WarmStartMode::Halved (these Jacobi iterations; SPlisHSPlasH): half of it, where the particle is
// predicted compressed (zero elsewhere). The halving and the reset keep the sum from growing
// without bound, as increments are never negative. All of it (1.0) makes the Jacobi pressures
// oscillate from step to step; half stays close to the cold-started result (docs/sph.md).
// WarmStartMode::Full (the Gauss-Seidel sweeps, which can lower the sum): all of it, everywhere.
constexpr double kHalvedWarmStart = 0.5;
namespace {
/// The signed residual r_i of BK17 Alg. 3 (density: rho*_i - 1, rho*_i = rho_i + dt Drho/Dt) or
/// Alg. 2 (divergence: dt Drho/Dt where the particle would end compressed; elsewhere only its
/// negative part, which releases pressure but never adds any at the thin free surface).
inline double signedResidual(bool divergence, double density, double rate, double dt) {
  const double predicted = density + dt * rate;
  return divergence ? (predicted > 1.0 ? dt * rate : std::min(dt * rate, 0.0)) : predicted - 1.0;
}

/// e_i = max(r_i, 0): the compression the solves correct and their error measures.
inline double compressionError(bool divergence, double density, double rate, double dt) {
  return std::max(signedResidual(divergence, density, rate, dt), 0.0);
}

/// compressionError with the rate of densityRate.
template <int D>
double predictedError(bool divergence, const SphPairs<D>& pairs, const SphScratch<D>& s,
                      std::span<const Vec<D>> v, double dt, std::size_t i) {
  return compressionError(divergence, pairs.density[i], densityRate<D>(pairs, s, v, std::uint32_t(i)), dt);
}
}  // namespace

namespace {
/// The solve's summed kappa, held in the warm start itself, back into the warm start's form
/// (kappa dt for the divergence solve).
template <int D>
void storeWarmStart(bool divergence, double dt, const SphScratch<D>& s, std::span<double> warm) {
  if (warm.empty() || s.kappaSum.data() != warm.data() || !divergence) return;
  parallelFor(0, warm.size(), [&](std::size_t i) { warm[i] = warm[i] * dt; }, 4096);
}
}  // namespace

template <int D>
void warmStartPressure(bool divergence, const SphPairs<D>& pairs, std::span<Vec<D>> v, double dt,
                       SphScratch<D>& s, std::span<double> warm, WarmStartMode mode) {
  const std::size_t n = pairs.fluidCount;
  const double scale = divergence ? dt : 1.0;
  if (warm.size() != n || n == 0) {  // no warm start: the sum starts at zero in the scratch
    s.ownKappaSum.assign(n, 0.0);
    s.kappaSum = s.ownKappaSum;
    return;
  }
  s.kappaSum = warm;  // summed in place, in kappa's form until storeWarmStart
  std::vector<double>().swap(s.ownKappaSum);
  if (mode == WarmStartMode::Full) {
    if (divergence) parallelFor(0, n, [&](std::size_t i) { warm[i] = warm[i] / scale; }, 4096);
  } else {
    parallelFor(0, n, [&](std::size_t i) {
      const bool compressed = predictedError<D>(divergence, pairs, s, std::span<const Vec<D>>(v), dt, i) > 0.0;
      warm[i] = compressed ? kHalvedWarmStart * warm[i] / scale : 0.0;
    }, 512);
  }
  applyPressure<D>(pairs, s, s.kappaSum, v, dt);
}

template <int D>
SolveResult solvePressure(const SphPairs<D>& pairs, const PressureSolve& solve, std::span<Vec<D>> v, SphScratch<D>& s) {
  const std::size_t n = pairs.fluidCount;
  const bool divergence = solve.divergence;
  const double dt = solve.dt, relaxation = solve.relaxation;
  s.kappa.assign(n, 0.0);
  if (!solve.warmApplied) warmStartPressure<D>(divergence, pairs, v, dt, s, solve.warm, WarmStartMode::Halved);
  const int minIterations = divergence ? 1 : 2;
  int it = 0;
  double error = 0.0;
  for (; it < solve.maxIterations; ++it) {
    const double sumError = parallelSum<double>(n, 0.0, [&](std::size_t i) {
      const double e = predictedError<D>(divergence, pairs, s, std::span<const Vec<D>>(v), dt, i);
      const double denom = s.pressureDenominator[i];
      s.kappa[i] = denom > 1e-300 ? relaxation * e / (dt * dt * denom) : 0.0;
      return e;
    });
    error = n ? sumError / double(n) : 0.0;
    if (!std::isfinite(error)) break;  // the warm start still goes back into its form
    if (it >= minIterations && error <= solve.tolerance) break;
    applyPressure<D>(pairs, s, s.kappa, v, dt);
    parallelFor(0, n, [&](std::size_t i) { s.kappaSum[i] += s.kappa[i]; }, 4096);
  }
  storeWarmStart<D>(divergence, dt, s, solve.warm);
  return {it, error};
}

// Projected Gauss-Seidel / SOR on the same system (the DFSPH Jacobi update applied particle by
// particle, in place; PSOR of Cryer 1971 for the compression-only constraint): at particle i,
// r_i from the current velocities, the summed kappa_i <- max(0, kappa_i + omega_i r_i /
// (dt^2 denominator_i)) (its change delta_i), then v_i -= dt delta_i (G_i + sum_j g_ij) and, for
// every fluid neighbour, v_j -= dt delta_i g_ji with g_ji = -g_ij (equal rest volumes): exactly
// the velocity change the Jacobi step gives for kappa_i. The system is then dt^2 B^T B (B: kappa ->
// velocity change, B^T: the density rate), symmetric positive semi-definite; each such update with
// 0 < omega_i < 2 lowers its quadratic energy, so projected SOR converges (Cryer 1971) whatever
// omega_i each update takes. The pair data are streamed once per sweep (Jacobi: twice) and
// updates propagate within the sweep.
// The projection acts on the summed kappa, not on the increment: a sweep lowers the pressure
// where the warm start (WarmStartMode::Full) left too much, so the last sub-step's pressure can be
// taken whole. With increments >= 0 it had to be halved (SPlisHSPlasH's rule), and every sub-step
// rebuilt half the hydrostatic pressure (docs/sph.md has the measurements).
// The lowering is not over-relaxed (kReleaseRelaxation): over-relaxed, the sweeps chatter on
// particles near the free surface; under-relaxed, too little is taken back where a splash
// separates and particles are thrown out.
// In parallel, one colour of cell blocks at a time (NeighborGrid: same-colour blocks share no
// neighbours), so the sweep is race-free and independent of the thread count. Periodic images
// join particles across the box, so periodic runs sweep the same order serially.
constexpr double kReleaseRelaxation = 1.0;
namespace {
#if defined(__SSE2__)
/// densityRate for D = 3 with each velocity read as the sweep writes it (x and y in one 16-byte
/// access, z in an 8-byte one): a read of the two halves of a 16-byte store separately cannot be
/// forwarded from the store buffer, and every rate read follows the previous particle's writes.
/// The sweeps run on equal rest volumes V, so V multiplies the sum once.
inline double sweepRate(const SphPairs<3>& pairs, const SphScratch<3>& s, std::span<const Vec<3>> v, std::uint32_t i) {
  const __m128d vi01 = _mm_loadu_pd(v[i].c), vi2 = _mm_load_sd(v[i].c + 2);
  __m128d acc01 = _mm_setzero_pd(), acc2 = _mm_setzero_pd();
  for (std::uint32_t k = pairs.begin(i); k < pairs.fluidEndOf(i); ++k) {
    const SphPair<3>& q = pairs.pair[k];
    const Vec<3>& vj = v[q.j];
    const __m128d x01 = _mm_cvtps_pd(_mm_castpd_ps(_mm_load_sd(reinterpret_cast<const double*>(&q.g[0]))));
    const __m128d x2 = _mm_cvtss_sd(_mm_setzero_pd(), _mm_load_ss(&q.g[2]));
    acc01 = _mm_add_pd(acc01, _mm_mul_pd(x01, _mm_sub_pd(vi01, _mm_loadu_pd(vj.c))));
    acc2 = _mm_add_sd(acc2, _mm_mul_sd(x2, _mm_sub_sd(vi2, _mm_load_sd(vj.c + 2))));
  }
  const __m128d sum = _mm_add_sd(_mm_add_sd(acc01, _mm_unpackhi_pd(acc01, acc01)), acc2);
  return s.volume[i] * _mm_cvtsd_f64(sum) + dot(v[i], s.wallGradient(pairs, i)) - s.wallVelocityRate(pairs, i);
}
#endif

/// Drho_i/Dt / rho0 in the sweep (densityRate, with sweepRate in 3D).
template <int D>
double sweepDensityRate(const SphPairs<D>& pairs, const SphScratch<D>& s, std::span<const Vec<D>> v, std::uint32_t i) {
#if defined(__SSE2__)
  if constexpr (D == 3) return sweepRate(pairs, s, v, i);
#endif
  return densityRate<D>(pairs, s, v, i);
}

/// The PSOR update of particle i's summed kappa for its residual r_i (projected SOR on the
/// accumulated value, Cryer 1971): kappa_i <- max(0, kappa_i + omega_i r_i / (dt^2 denominator_i)),
/// omega_i = omega where r_i > 0 (compression) and kReleaseRelaxation where r_i < 0. Returns the
/// change, 0 (nothing to do) where kappa_i stays 0 or the denominator vanishes.
template <int D>
double relaxationIncrement(SphScratch<D>& s, double r, double dt, double omega, std::uint32_t i) {
  const double denom = s.pressureDenominator[i];
  const double before = s.kappaSum[i];
  if ((r <= 0.0 && before == 0.0) || !(denom > 1e-300)) return 0.0;
  const double after = std::max(0.0, before + (r > 0.0 ? omega : kReleaseRelaxation) * r / (dt * dt * denom));
  s.kappaSum[i] = after;
  return after - before;
}

template <int D>
double relaxParticle(bool divergence, const SphPairs<D>& pairs, SphScratch<D>& s, std::span<Vec<D>> v, double dt,
                     double omega, std::uint32_t i) {
  const double rate = sweepDensityRate<D>(pairs, s, std::span<const Vec<D>>(v), i);
  const double r = signedResidual(divergence, pairs.density[i], rate, dt), e = std::max(r, 0.0);
  const double delta = relaxationIncrement<D>(s, r, dt, omega, i);
  if (delta == 0.0) return e;
  // v_j += dt delta V g_ij for every fluid neighbour, and v_i -= dt delta (G_i + V sum_j g_ij),
  // the fluid sum taken in the same loop.
  const double scale = dt * delta;
  const double pairScale = scale * s.volume[i];  // equal volumes: V gradW_ji = -V gradW_ij
  Vec<D> fluidSum{};
#if defined(__SSE2__)
  if constexpr (D == 3) {  // the same access widths as sweepRate's reads
    __m128d sum01 = _mm_setzero_pd(), sum2 = _mm_setzero_pd();
    for (std::uint32_t k = pairs.begin(i); k < pairs.fluidEndOf(i); ++k) {
      const SphPair<3>& q = pairs.pair[k];
      double* vj = v[q.j].c;
      const __m128d f = _mm_set1_pd(pairScale);
      const __m128d x01 = _mm_cvtps_pd(_mm_castpd_ps(_mm_load_sd(reinterpret_cast<const double*>(&q.g[0]))));
      const __m128d x2 = _mm_cvtss_sd(_mm_setzero_pd(), _mm_load_ss(&q.g[2]));
      _mm_storeu_pd(vj, _mm_add_pd(_mm_loadu_pd(vj), _mm_mul_pd(f, x01)));
      _mm_store_sd(vj + 2, _mm_add_sd(_mm_load_sd(vj + 2), _mm_mul_sd(f, x2)));
      sum01 = _mm_add_pd(sum01, x01);
      sum2 = _mm_add_sd(sum2, x2);
    }
    _mm_storeu_pd(fluidSum.c, sum01);
    _mm_store_sd(fluidSum.c + 2, sum2);
  } else
#endif
  {
    for (std::uint32_t k = pairs.begin(i); k < pairs.fluidEndOf(i); ++k) {
      const SphPair<D>& q = pairs.pair[k];
      for (int c = 0; c < D; ++c) {
        v[q.j][c] += pairScale * double(q.g[c]);
        fluidSum[c] += double(q.g[c]);
      }
    }
  }
  v[i] -= (s.wallGradient(pairs, i) + fluidSum * s.volume[i]) * scale;
  return e;
}

#if defined(MOLTEN_AVX2_KERNELS)

/// The 3D PSOR step of relaxParticle for a block's particles with AVX2 + FMA: a velocity is one
/// 256-bit vector (PaddedVec3, w = 0), a pair's gradW_ij one 128-bit load (g, then j in the fourth
/// lane, which is masked to zero). Returns the sum of e_i met.
__attribute__((target("avx2,fma"))) double relaxBlockAvx2(bool divergence, const SphPairs<3>& pairs,
                                                            SphScratch<3>& s, PaddedVec3* v, double dt,
                                                            double omega, std::span<const std::uint32_t> particles) {
  const SphPair<3>* pp = pairs.pair.data();
  const std::uint32_t n = pairs.fluidCount;
  double total = 0.0;
  for (const std::uint32_t i : particles) {
    if (i >= n) continue;
    const std::uint32_t begin = pairs.offset[i], end = pairs.fluidEnd[i];
    const __m256d vi = _mm256_load_pd(v[i].c);
    __m256d sum = _mm256_setzero_pd();
    for (std::uint32_t k = begin; k < end; ++k) {
      sum = _mm256_fmadd_pd(pairVectorAvx2(pp[k]), _mm256_sub_pd(vi, _mm256_load_pd(v[pp[k].j].c)), sum);
    }
    const std::uint32_t wall = pairs.wallIndex[i];
    const Vec<3> G = wall == SphPairs<3>::kNoWalls ? Vec<3>{} : s.boundaryGradient[wall];
    const double c = wall == SphPairs<3>::kNoWalls ? 0.0 : s.boundaryRate[wall];
    const double V = s.volume[i];
    const double rate = V * horizontalSumAvx2(sum) + (v[i].c[0] * G[0] + v[i].c[1] * G[1] + v[i].c[2] * G[2]) - c;
    const double r = signedResidual(divergence, pairs.density[i], rate, dt);
    total += std::max(r, 0.0);
    const double delta = relaxationIncrement<3>(s, r, dt, omega, i);
    if (delta == 0.0) continue;
    // v_j += dt delta V g_ij, and v_i -= dt delta (G_i + V sum_j g_ij) with the sum from the same loop.
    const __m256d pairScale = _mm256_set1_pd(dt * delta * V);
    __m256d fluidSum = _mm256_setzero_pd();
    for (std::uint32_t k = begin; k < end; ++k) {
      double* vj = v[pp[k].j].c;
      const __m256d g = pairVectorAvx2(pp[k]);
      _mm256_store_pd(vj, _mm256_fmadd_pd(pairScale, g, _mm256_load_pd(vj)));
      fluidSum = _mm256_add_pd(fluidSum, g);
    }
    const __m256d pressure = _mm256_fmadd_pd(fluidSum, _mm256_set1_pd(V), _mm256_setr_pd(G[0], G[1], G[2], 0.0));
    _mm256_store_pd(v[i].c, _mm256_fnmadd_pd(pressure, _mm256_set1_pd(dt * delta), vi));
  }
  return total;
}
#endif

/// One PSOR sweep, one colour of blocks at a time; relaxBlock(particles of a block) relaxes them
/// in order and returns the sum of their e_i as met (each before its own update).
template <int D, class RelaxBlock>
double relaxSweep(const NeighborGrid<D>& grid, bool serial, SphScratch<D>& s, RelaxBlock&& relaxBlock) {
  double total = 0.0;
  for (int colour = 0; colour < NeighborGrid<D>::kColours; ++colour) {
    const auto blocks = grid.blocksOfColour(colour);
    s.blockError.assign(blocks.size(), 0.0);
    auto block = [&](std::size_t q) { s.blockError[q] = relaxBlock(grid.particlesInBlock(blocks[q])); };
    if (serial) {
      for (std::size_t q = 0; q < blocks.size(); ++q) block(q);
    } else {
      parallelFor(0, blocks.size(), block, 1);
    }
    for (double e : s.blockError) total += e;
  }
  return total;
}
}  // namespace

template <int D>
SolveResult solvePressureGS(const SphPairs<D>& pairs, const NeighborGrid<D>& grid, bool periodic,
                            const PressureSolve& solve, std::span<Vec<D>> v, SphScratch<D>& s) {
  const std::size_t n = pairs.fluidCount;
  const bool divergence = solve.divergence;
  const double dt = solve.dt, relaxation = solve.relaxation;
  if (!solve.warmApplied) warmStartPressure<D>(divergence, pairs, v, dt, s, solve.warm, WarmStartMode::Full);
  const int minIterations = divergence ? 1 : 2;
  int it = 0;
  double error = 0.0;
  auto scalarBlock = [&](std::span<const std::uint32_t> particles) {
    double acc = 0.0;
    for (std::uint32_t i : particles)
      if (i < n) acc += relaxParticle<D>(divergence, pairs, s, v, dt, relaxation, i);
    return acc;
  };
  bool wide = false;
  PaddedVec3* padded = nullptr;
#if defined(MOLTEN_AVX2_KERNELS)
  if constexpr (D == 3) {
    wide = simd::avx2();
    if (wide) {
      padded = paddedVectors(s.paddedVelocity, n);
      parallelFor(0, n, [&](std::size_t i) { padded[i] = {{v[i][0], v[i][1], v[i][2], 0.0}}; }, 4096);
    }
  }
#endif
  auto sweep = [&] {
#if defined(MOLTEN_AVX2_KERNELS)
    if constexpr (D == 3)
      if (wide)
        return relaxSweep<D>(grid, periodic, s, [&](std::span<const std::uint32_t> particles) {
          return relaxBlockAvx2(divergence, pairs, s, padded, dt, relaxation, particles);
        });
#endif
    return relaxSweep<D>(grid, periodic, s, scalarBlock);
  };
  while (it < solve.maxIterations) {
    const double sum = sweep();
    ++it;
    error = n ? sum / double(n) : 0.0;
    if (!std::isfinite(error)) break;
    if (it >= minIterations && error <= solve.tolerance) break;
  }
  if (wide)
    parallelFor(0, n, [&](std::size_t i) {
      for (int c = 0; c < D; ++c) v[i][c] = padded[i].c[c];
    }, 4096);
  storeWarmStart<D>(divergence, dt, s, solve.warm);
  return {it, error};
}

#define MOLTEN_INSTANTIATE_SPH_PRESSURE(D)                                                              \
  template void computeDensities<D>(const SphPairs<D>&, const SphBoundary<D>&, SphScratch<D>&);          \
  template SolveResult solvePressure<D>(const SphPairs<D>&, const PressureSolve&, std::span<Vec<D>>,          \
                                        SphScratch<D>&);                                                     \
  template void warmStartPressure<D>(bool, const SphPairs<D>&, std::span<Vec<D>>, double, SphScratch<D>&,        \
                                     std::span<double>, WarmStartMode);                               \
  template SolveResult solvePressureGS<D>(const SphPairs<D>&, const NeighborGrid<D>&, bool, const PressureSolve&, \
                                          std::span<Vec<D>>, SphScratch<D>&);

MOLTEN_INSTANTIATE_SPH_PRESSURE(2)
MOLTEN_INSTANTIATE_SPH_PRESSURE(3)

}  // namespace molten
