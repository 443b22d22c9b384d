// The seed field's corrected reading (shared/docs/clavet2005.md §9, "sane reading" column) and the
// evaluation entry point. The Literal reading lives in seed_field_literal.cpp.
#include "models/seed_field.h"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <numeric>
#include <string>

#include "core/parallel.h"

namespace molten {
namespace {

/// Reduced mass m_i m_j / (m_i + m_j): the pair's share that makes F = m I / (2 dt) for equal
/// masses and keeps unequal pairs equal and opposite (as clavet.cpp's mass-weighted shares).
inline double reducedMass(double mi, double mj) { return mi * mj / (mi + mj); }

}  // namespace

Status validateSeedField(const SeedFieldSettings& s) {
  const auto [key, range] = firstKeyOutOfRange(s, seedFieldKeys());
  if (!key.empty()) return Error{"seed field: " + key + " must be " + range};
  if (!(std::isfinite(s.fps) && s.fps > 0.0)) return Error{"seed field: fps must be finite and > 0"};
  return okStatus();
}

void agesInFrames(std::span<const double> ages, double fps, std::vector<double>& frames) {
  frames.resize(ages.size());
  for (std::size_t i = 0; i < ages.size(); ++i) frames[i] = ages[i] * fps;
}

double maxFramesAt(const SeedFieldSettings& s, int frame) {
  return s.maxFrames > 0 ? double(s.maxFrames) : double(frame) + 1.0;
}

// Seed lines 4–13 corrected: n = (x_j - x_i)/r, q = r/h < 1, I = dt (1-q)(visc u + beta u^2)
// (Clavet 2005 Alg. 5), clamped pairwise so it never reverses the approach (|S I| <= u), as a force
// F = mu S I / dt (= m I/(2 dt) per particle for equal masses). Swapping i and j negates it exactly.
template <int D>
Vec<D> viscosityPairForce(const Vec<D>& rij, const Vec<D>& vij, double mu, double ageFactor,
                          const SeedFieldSettings& s, double dt) {
  const double h = 2.0 * s.radius;
  const double r = norm(rij);
  if (!(r < h) || r <= 0.0) return Vec<D>{};
  const Vec<D> n = rij / r;
  const double u = dot(vij, n);
  if (!(u > 0.0)) return Vec<D>{};
  const double q = r / h;
  const double coefficient = ageFactor * (s.viscosity * u + s.beta * u * u);
  const double impulse = std::min(s.impulseScale * dt * (1.0 - q) * coefficient, u);
  return n * (-mu * impulse / dt);
}

// Seed lines 1–15 corrected: every grid pair, each particle gathering its own side (no scatter,
// no atomics; the sum order is the grid's, independent of the thread count).
template <int D>
std::size_t correctedViscosity(const FieldParticles<D>& p, std::span<const double> ageFraction,
                               const NeighborGrid<D>& grid, const SeedFieldSettings& s, double dt,
                               std::span<Vec<D>> forces) {
  if (s.viscosity == 0.0 && s.beta == 0.0) return 0;
  return parallelSum<std::size_t>(p.size(), 0, [&](std::size_t i) {
    Vec<D> f{};
    std::size_t active = 0;
    for (std::uint32_t j : grid.neighbors(std::uint32_t(i))) {
      const double ageFactor = 1.0 + s.thickening * 0.5 * (ageFraction[i] + ageFraction[j]);
      const Vec<D> fij = viscosityPairForce(p.positions[j] - p.positions[i], p.velocities[i] - p.velocities[j],
                                            reducedMass(p.masses[i], p.masses[j]), ageFactor, s, dt);
      if (fij == Vec<D>{}) continue;
      f += fij;
      active += j > i;  // each pair counted once
    }
    forces[i] += f;
    return active;
  });
}

// Seed lines 16–19 and 23 corrected: the centre of mass of the neighbours within R (relative positions,
// so it is origin-independent), a pull k_c (c_i - x_i) per unit mass for particles older than the
// threshold. Not momentum-conserving, like the seed (a one-sided pull); see docs/seed_field.md.
template <int D>
void correctedCohesion(const FieldParticles<D>& p, std::span<const double> ageFrames,
                       const NeighborGrid<D>& grid, const SeedFieldSettings& s, std::span<Vec<D>> forces) {
  if (s.cohesion == 0.0) return;
  const double R = s.cohesionRadiusRatio * s.radius;
  parallelFor(0, p.size(), [&](std::size_t i) {
    if (!(ageFrames[i] > s.ageThreshold)) return;
    Vec<D> weighted{};
    double mass = 0.0;
    for (std::uint32_t j : grid.neighbors(std::uint32_t(i))) {
      const Vec<D> rij = p.positions[j] - p.positions[i];
      if (!(squaredNorm(rij) < R * R)) continue;
      weighted += rij * p.masses[j];
      mass += p.masses[j];
    }
    if (mass > 0.0) forces[i] += weighted * (p.masses[i] * s.cohesion / mass);
  }, 512);
}

// Seed lines 24–25 corrected: the seed fades forces with age (old lava runnier); the report's intent
// is cooling (Figure 1: older = slower), so drag grows with age instead.
template <int D>
void coolingDrag(const FieldParticles<D>& p, std::span<const double> ageFraction, const SeedFieldSettings& s,
                 std::span<Vec<D>> forces) {
  if (s.cooling == 0.0) return;
  parallelFor(0, p.size(), [&](std::size_t i) {
    forces[i] -= p.velocities[i] * (s.cooling * ageFraction[i] * p.masses[i]);
  }, 4096);
}

// Seed line 27 (outForce += gravity*0.1) with the 0.1 as a setting and the mass that makes it an
// acceleration (Maya's default particle mass is 1, so the seed could omit it).
template <int D>
void scaledGravity(const FieldParticles<D>& p, const Vec<D>& gravity, double scale, std::span<Vec<D>> forces) {
  if (scale == 0.0) return;
  parallelFor(0, p.size(), [&](std::size_t i) { forces[i] += gravity * (scale * p.masses[i]); }, 4096);
}

template <int D>
FieldReport SeedField<D>::evaluate(const FieldParticles<D>& p, const Vec<D>& gravity, double dt, int frame,
                                   std::span<Vec<D>> forces) {
  [[maybe_unused]] const std::size_t n = p.size();
  assert(p.velocities.size() == n && p.masses.size() == n && p.ages.size() == n && forces.size() == n);
  assert(p.ids.empty() || p.ids.size() == n);
  assert(dt > 0.0 && frame >= 0 && validateSeedField(settings_).ok());
  std::fill(forces.begin(), forces.end(), Vec<D>{});
  agesInFrames(p.ages, settings_.fps, ageFrames_);
  return settings_.mode == SeedFieldMode::Literal ? evaluateLiteral(p, gravity, dt, frame, forces)
                                                  : evaluateCorrected(p, gravity, dt, frame, forces);
}

template <int D>
FieldReport SeedField<D>::evaluateLiteral(const FieldParticles<D>& p, const Vec<D>& gravity, double dt,
                                          int frame, std::span<Vec<D>> forces) {
  const std::size_t n = p.size();
  order_.resize(n);
  std::iota(order_.begin(), order_.end(), 0u);
  if (!p.ids.empty())
    std::stable_sort(order_.begin(), order_.end(), [&](std::uint32_t a, std::uint32_t b) { return p.ids[a] < p.ids[b]; });
  centre_.assign(n, Vec<D>{});
  FieldReport report;
  report.activePairs = literalPairs<D>(p, ageFrames_, settings_, dt, order_, forces, centre_);
  literalFinish<D>(ageFrames_, settings_, maxFramesAt(settings_, frame), gravity, centre_, forces);
  return report;
}

template <int D>
FieldReport SeedField<D>::evaluateCorrected(const FieldParticles<D>& p, const Vec<D>& gravity, double dt,
                                            int frame, std::span<Vec<D>> forces) {
  const SeedFieldSettings& s = settings_;
  const double maxFrames = maxFramesAt(s, frame);
  ageFraction_.resize(p.size());
  for (std::size_t i = 0; i < p.size(); ++i) ageFraction_[i] = std::clamp(ageFrames_[i] / maxFrames, 0.0, 1.0);
  grid_.build(p.positions, std::max(2.0 * s.radius, s.cohesionRadiusRatio * s.radius));
  FieldReport report;
  report.meanNeighbors = p.size() ? double(grid_.totalNeighbors()) / double(p.size()) : 0.0;
  report.activePairs = correctedViscosity(p, ageFraction_, grid_, s, dt, forces);
  correctedCohesion(p, ageFrames_, grid_, s, forces);
  coolingDrag(p, ageFraction_, s, forces);
  scaledGravity(p, gravity, s.gravityScale, forces);
  return report;
}

#define MOLTEN_INSTANTIATE_SEED_FIELD(D)                                                              \
  template Vec<D> viscosityPairForce<D>(const Vec<D>&, const Vec<D>&, double, double,                 \
                                        const SeedFieldSettings&, double);                            \
  template std::size_t correctedViscosity<D>(const FieldParticles<D>&, std::span<const double>,       \
                                             const NeighborGrid<D>&, const SeedFieldSettings&, double, \
                                             std::span<Vec<D>>);                                      \
  template void correctedCohesion<D>(const FieldParticles<D>&, std::span<const double>,               \
                                     const NeighborGrid<D>&, const SeedFieldSettings&, std::span<Vec<D>>); \
  template void coolingDrag<D>(const FieldParticles<D>&, std::span<const double>,                     \
                               const SeedFieldSettings&, std::span<Vec<D>>);                          \
  template void scaledGravity<D>(const FieldParticles<D>&, const Vec<D>&, double, std::span<Vec<D>>); \
  template class SeedField<D>;

MOLTEN_INSTANTIATE_SEED_FIELD(2)
MOLTEN_INSTANTIATE_SEED_FIELD(3)

}  // namespace molten
