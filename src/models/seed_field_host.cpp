#include "models/seed_field_host.h"

#include <algorithm>
#include <cmath>

#include "core/parallel.h"
#include "models/clavet.h"

namespace molten {
namespace {

/// Frame number at a time: floor(t fps), with a hair of slack so that t = k/fps accumulated from
/// substeps of 1/(fps substeps) lands on frame k and not k - 1.
int frameAt(double time, double fps) { return std::max(0, int(std::floor(time * fps + 1e-6))); }

template <int D>
StepReport summarise(const ParticleSet<D>& p, const FieldReport& field, double dt) {
  StepReport report;
  report.dt = dt;
  report.particles = p.size();
  report.meanNeighbors = field.meanNeighbors;
  double top = 0.0;
  bool finite = true;
  const auto x = p.positions();
  const auto v = p.velocities();
  for (std::size_t i = 0; i < p.size(); ++i) {
    const double s2 = squaredNorm(v[i]);
    finite = finite && std::isfinite(s2) && isFinite(x[i]);
    top = std::max(top, s2);
  }
  report.maxSpeed = std::sqrt(top);
  report.finite = finite;
  return report;
}

}  // namespace

template <int D>
void applyFieldForces(std::span<Vec<D>> v, std::span<const double> m, std::span<const Vec<D>> force, double dt) {
  parallelFor(0, v.size(), [&](std::size_t i) { v[i] += force[i] * (dt / m[i]); }, 4096);
}

// Maya's solver order around a field: evaluate at the start-of-step state, integrate velocity, then
// position with the new velocity (semi-implicit Euler), then collide. Collisions use Clavet 2005
// Sec. 6 (resolveCollisions works on positions), so velocities are re-derived from the move.
template <int D>
StepReport SeedFieldHost<D>::step(ParticleSet<D>& particles, std::span<const Collider<D>> colliders,
                                  const Vec<D>& gravity, double dt) {
  const auto ages = particles.ages();
  ages_.assign(ages.begin(), ages.end());
  force_.resize(particles.size());
  const FieldParticles<D> view{particles.positions(), particles.velocities(), particles.masses(), ages_,
                               particles.ids()};
  const FieldReport field = field_.evaluate(view, gravity, dt, frameAt(time_, settings().fps), force_);
  applyFieldForces<D>(particles.velocities(), particles.masses(), force_, dt);
  predictPositions(particles, dt);
  resolveCollisions<D>(particles, colliders, settings().collisionMargin, dt);
  velocitiesFromPositions(particles, dt);
  time_ += dt;
  return summarise(particles, field, dt);
}

template void applyFieldForces<2>(std::span<Vec<2>>, std::span<const double>, std::span<const Vec<2>>, double);
template void applyFieldForces<3>(std::span<Vec<3>>, std::span<const double>, std::span<const Vec<3>>, double);
template class SeedFieldHost<2>;
template class SeedFieldHost<3>;

}  // namespace molten
