#pragma once
// A host integrator for the seed field, playing Maya's particle solver around a field node: per step
// it asks the field for forces, integrates them (semi-implicit Euler) and resolves collisions. This
// is what lets a scene run `"model": {"type": "seed_field"}` with molten's emitters, colliders and
// caches. The field itself (models/seed_field.h) integrates nothing, like the seed's node.
#include <span>
#include <vector>

#include "core/collider.h"
#include "core/particles.h"
#include "models/seed_field.h"
#include "models/step_report.h"

namespace molten {

template <int D>
class SeedFieldHost {
 public:
  explicit SeedFieldHost(const SeedFieldSettings& settings) : field_(settings) {}

  /// One solver step: F = field(x, v, m, age); v += F/m dt; x += v dt; collisions.
  /// The scene's gravity reaches the particles only through the field (gravity_scale, seed line 27),
  /// as in the seed, whose Maya scene had no separate gravity field.
  StepReport step(ParticleSet<D>& particles, std::span<const Collider<D>> colliders, const Vec<D>& gravity,
                  double dt);

  const SeedFieldSettings& settings() const { return field_.settings(); }
  /// Seconds simulated by this host (frame = floor(time * fps) is passed to the field).
  double time() const { return time_; }
  /// Continues from a checkpoint taken at time t.
  void restoreTime(double t) { time_ = t; }
  /// The last step's forces, N, one per particle (for tests and diagnostics).
  std::span<const Vec<D>> forces() const { return force_; }

 private:
  SeedField<D> field_;
  std::vector<double> ages_;   // per-step copy of the particle ages as double, s
  std::vector<Vec<D>> force_;  // per-step field output, N
  double time_ = 0.0;
};

/// v_i += F_i / m_i dt: what Maya's solver does with a field's output.
template <int D>
void applyFieldForces(std::span<Vec<D>> v, std::span<const double> m, std::span<const Vec<D>> force, double dt);

extern template class SeedFieldHost<2>;
extern template class SeedFieldHost<3>;

}  // namespace molten
