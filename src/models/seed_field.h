#pragma once
// The seed's Maya field node (Camarda & Johnson 2015, "Imparting High Viscosity Behavior On
// Particle Systems", Algorithm 1) as a host-agnostic force field: given particle state it returns
// one force per particle and integrates nothing (the host does, as Maya's particle solver did).
// Two readings (docs/seed_field.md, shared/docs/clavet2005.md §9):
//   Literal   — the printed pseudocode wherever it is well-defined, quirks included, O(N^2).
//   Corrected — the sane reading: Clavet 2005 Alg. 5 viscosity as an equal-and-opposite force on a
//               neighbour grid, cohesion towards the neighbour centroid, age-driven cooling.
#include <cstdint>
#include <span>
#include <vector>

#include "core/field_spec.h"
#include "core/neighbor_grid.h"
#include "core/result.h"
#include "core/vec.h"

namespace molten {

enum class SeedFieldMode {
  Literal,    ///< Algorithm 1 as printed (not translation invariant, acts on far pairs only)
  Corrected,  ///< default: §9's sane reading
};

/// The seed's user parameters, names mapped (seed name in brackets). Lengths in m, ages in frames.
struct SeedFieldSettings {
  double radius = 0.05;             ///< [r] m, > 0: user radius; interaction radius h = 2 r
  double viscosity = 2.5;           ///< [visc] 1/s, >= 0: linear impulse coefficient (Alg. 5 sigma)
  double beta = 0.5;                ///< [beta] 1/m, >= 0: quadratic impulse coefficient (Alg. 5)
  double impulseScale = 1.0;        ///< [S] 1, > 0: impulse gain (cancels for viscosity in Literal)
  int maxFrames = 120;              ///< [MAXFRAMES] frames, >= 0: age of full cooling; 0: frame + 1
  double ageThreshold = 50.0;       ///< [50.0f] frames, >= 0: cohesion acts on older particles only
  double cohesionRadiusRatio = 2.5; ///< [R = 2.5 r] 1, > 0: cohesion radius R over r
  double cohesion = 0.5;            ///< [center*0.5] Literal: gain on summed positions; Corrected: k_c, 1/s^2
  double cooling = 2.0;             ///< Corrected, 1/s, >= 0: drag rate -c m v at age = MAXFRAMES
  double thickening = 4.0;          ///< Corrected, 1, >= 0: visc, beta x (1 + thickening a) at age fraction a
  double gravityScale = 0.1;        ///< [gravity*0.1] 1: share of gravity the field adds
  double fps = 24.0;                ///< frames/s, > 0: converts ages in seconds to frames
  double collisionMargin = 0.025;   ///< m, >= 0: molten's host integrator only (kept off colliders)
  SeedFieldMode mode = SeedFieldMode::Corrected;
};

/// Checks ranges; the message names the offending setting (C API and scene use the same checks).
Status validateSeedField(const SeedFieldSettings& s);
/// The seed field's keys (name, unit, range, default, meaning), as scene files spell them.
const std::vector<FieldSpec<SeedFieldSettings>>& seedFieldKeys();

/// The particle state a field reads. ids is optional (empty: index order); it only fixes the
/// Literal mode's "for each particle j > i" order, so that sorting the arrays does not change it.
template <int D>
struct FieldParticles {
  std::span<const Vec<D>> positions;   ///< m
  std::span<const Vec<D>> velocities;  ///< m/s
  std::span<const double> masses;      ///< kg, > 0
  std::span<const double> ages;        ///< s since emission
  std::span<const std::uint32_t> ids;  ///< optional, distinct
  std::size_t size() const { return positions.size(); }
};

/// What one evaluation saw (for StepReport; no logging in the math).
struct FieldReport {
  double meanNeighbors = 0.0;   ///< Corrected: grid neighbours within max(h, R) per particle
  std::size_t activePairs = 0;  ///< pairs that exchanged a viscosity impulse
};

/// A seed field instance: settings plus scratch. Instances share nothing (thread-safe across
/// instances); one instance must not be evaluated from two threads at once.
template <int D>
class SeedField {
 public:
  explicit SeedField(const SeedFieldSettings& settings) : settings_(settings) {}

  /// Overwrites forces (N, size() entries) with the field's force on every particle.
  /// Preconditions (asserted, checked by the C API): sizes match, settings valid, dt > 0, frame >= 0.
  FieldReport evaluate(const FieldParticles<D>& p, const Vec<D>& gravity, double dt, int frame,
                       std::span<Vec<D>> forces);

  const SeedFieldSettings& settings() const { return settings_; }

 private:
  SeedFieldSettings settings_;
  NeighborGrid<D> grid_;
  FieldReport evaluateLiteral(const FieldParticles<D>& p, const Vec<D>& gravity, double dt, int frame,
                              std::span<Vec<D>> forces);
  FieldReport evaluateCorrected(const FieldParticles<D>& p, const Vec<D>& gravity, double dt, int frame,
                                std::span<Vec<D>> forces);

  std::vector<double> ageFrames_, ageFraction_;
  std::vector<std::uint32_t> order_;
  std::vector<Vec<D>> centre_;
};

// Sub-steps, free functions over data (exposed for tests and other hosts).

/// Seed ages are compared with 50 and divided by MAXFRAMES, so they are frames: age_s * fps.
void agesInFrames(std::span<const double> ages, double fps, std::vector<double>& frames);
/// MAXFRAMES: the setting, or (0) the frames simulated so far, frame + 1.
double maxFramesAt(const SeedFieldSettings& s, int frame);

/// Literal: every pair i < j (in id order) — seed lines 1–22, the impulses and the centre sums.
template <int D>
std::size_t literalPairs(const FieldParticles<D>& p, std::span<const double> ageFrames,
                         const SeedFieldSettings& s, double dt, std::span<const std::uint32_t> order,
                         std::span<Vec<D>> forces, std::span<Vec<D>> centre);
/// Literal: seed lines 23–27 per particle (centre, age fade, /= S*5, gravity).
template <int D>
void literalFinish(std::span<const double> ageFrames, const SeedFieldSettings& s, double maxFrames,
                   const Vec<D>& gravity, std::span<const Vec<D>> centre, std::span<Vec<D>> forces);

/// Corrected pair force on i from j (Alg. 5 impulse as a force), zero unless approaching, q < 1.
/// rij = x_j - x_i, vij = v_i - v_j, mu = reduced mass, ageFactor = 1 + thickening a_ij.
template <int D>
Vec<D> viscosityPairForce(const Vec<D>& rij, const Vec<D>& vij, double mu, double ageFactor,
                          const SeedFieldSettings& s, double dt);
/// Corrected: the sum of viscosityPairForce over grid neighbours, gathered per particle.
template <int D>
std::size_t correctedViscosity(const FieldParticles<D>& p, std::span<const double> ageFraction,
                               const NeighborGrid<D>& grid, const SeedFieldSettings& s, double dt,
                               std::span<Vec<D>> forces);
/// Corrected: m_i k_c (c_i - x_i) towards the mass centroid of neighbours within R, for old i.
template <int D>
void correctedCohesion(const FieldParticles<D>& p, std::span<const double> ageFrames,
                       const NeighborGrid<D>& grid, const SeedFieldSettings& s, std::span<Vec<D>> forces);
/// Corrected cooling: drag -c a_i m_i v_i, a_i = min(age_i / MAXFRAMES, 1).
template <int D>
void coolingDrag(const FieldParticles<D>& p, std::span<const double> ageFraction, const SeedFieldSettings& s,
                 std::span<Vec<D>> forces);
/// Corrected gravity share: m_i gravityScale g.
template <int D>
void scaledGravity(const FieldParticles<D>& p, const Vec<D>& gravity, double scale, std::span<Vec<D>> forces);

extern template class SeedField<2>;
extern template class SeedField<3>;

}  // namespace molten
