#pragma once
// Clavet, Beaudoin & Poulin 2005, "Particle-based viscoelastic fluid simulation" (SCA 2005).
// step() is Algorithm 1 of the paper as a sequence of named sub-steps.
#include <span>
#include <vector>

#include "core/collider.h"
#include "core/neighbor_grid.h"
#include "core/particles.h"
#include "models/step_report.h"

namespace molten {

enum class ClavetExecution {
  Parallel,  ///< default: in-place updates over a 3^D colouring of grid cells (deterministic)
  Serial,    ///< reference: the paper's in-place order over particle indices
};
enum class SpringRestLength { Radius, Current };

/// Parameters in SI units (the paper's per-step constants rescaled: k_SI = k L / dt^2, ...).
struct ClavetSettings {
  double radius = 0.1;              ///< h, m, > 0: interaction radius
  double restDensity = 10.0;        ///< rho0, dimensionless sum of (1-q)^2, > 0
  double stiffness = 40.0;          ///< k, m/s^2, >= 0 (Alg. 2 pressure)
  double nearStiffness = 100.0;     ///< k_near, m/s^2, >= 0 (Alg. 2 near pressure)
  double linearViscosity = 0.0;     ///< sigma, 1/s, >= 0 (Alg. 5)
  double quadraticViscosity = 1.0;  ///< beta, 1/m, >= 0 (Alg. 5)
  bool springs = false;             ///< viscoelastic springs (Alg. 3 and 4)
  double springStiffness = 3000.0;  ///< k_spring, 1/s^2, >= 0
  double yieldRatio = 0.1;          ///< gamma, [0, 1]: tolerable deformation d = gamma L
  double plasticity = 0.3;          ///< alpha, 1/s, >= 0: rest-length relaxation rate
  SpringRestLength springRestLength = SpringRestLength::Radius;
  double collisionMargin = 0.0;     ///< m, >= 0: particle radius kept off collider surfaces
  double neighborSkin = 0.15;       ///< fraction of h, [0, 1]: Verlet-list margin (speed only)
  ClavetExecution execution = ClavetExecution::Parallel;
};

template <int D>
class ClavetModel {
 public:
  explicit ClavetModel(const ClavetSettings& settings) : settings_(settings) {}

  /// One time step of Algorithm 1.
  StepReport step(ParticleSet<D>& particles, std::span<const Collider<D>> colliders,
                  const Vec<D>& gravity, double dt);

  const ClavetSettings& settings() const { return settings_; }
  ClavetSettings& settings() { return settings_; }
  const NeighborGrid<D>& grid() const { return grid_; }
  /// Neighbour-list builds so far (the lists are reused while they stay exact).
  long neighborBuilds() const { return builds_; }
  /// Forces a rebuild at the next step. Called at frame starts, so that a run resumed from a
  /// checkpoint follows bit for bit the path of an uninterrupted one (list order matters).
  void invalidateNeighbors() { builtVersion_ = ~0ull; }

 private:
  void updateNeighbors(const ParticleSet<D>& particles);

  ClavetSettings settings_;
  NeighborGrid<D> grid_;
  std::vector<Vec<D>> builtAt_;          // positions at the last list build
  std::uint64_t builtVersion_ = ~0ull;   // particle layout at the last list build
  long builds_ = 0;
  std::vector<Vec<D>> springDisplacement_;  // per-step scratch (Jacobi springs)
};

// The sub-steps, free functions over particle data (exposed for tests and other compositions).
template <int D> void applyExternalForces(std::span<Vec<D>> v, const Vec<D>& g, double dt);
template <int D>
void applyViscosity(ParticleSet<D>& p, const NeighborGrid<D>& grid, const ClavetSettings& s, double dt);
template <int D> void predictPositions(ParticleSet<D>& p, double dt);
template <int D>
void adjustSprings(ParticleSet<D>& p, const NeighborGrid<D>& grid, const ClavetSettings& s, double dt);
template <int D>
void applySpringDisplacements(ParticleSet<D>& p, const ClavetSettings& s, double dt,
                              std::vector<Vec<D>>& scratch);
template <int D>
void doubleDensityRelaxation(ParticleSet<D>& p, const NeighborGrid<D>& grid, const ClavetSettings& s,
                             double dt);
template <int D>
void resolveCollisions(ParticleSet<D>& p, std::span<const Collider<D>> colliders, double margin, double dt);
template <int D> void velocitiesFromPositions(ParticleSet<D>& p, double dt);

/// Unit direction of a pair position correction: the line of centres at the start of the step
/// (x_prev). The paper uses the predicted positions; with those, L = Σ m x×v drifts by Σ m Δx×v
/// every step. Along x_j,prev - x_i,prev it is conserved
/// exactly, because x_{n+1}×v_{n+1} = x_n×v_{n+1} for every particle. Falls back to the current
/// line for coincident start positions.
template <int D>
inline Vec<D> pairDirection(const Vec<D>& prevI, const Vec<D>& prevJ, const Vec<D>& rij, double r) {
  const Vec<D> d = prevJ - prevI;
  const double len = norm(d);
  return len > 1e-9 * r ? d / len : rij / r;
}

/// Viscosity impulse magnitude of Alg. 5, clamped so it never reverses the approach (|I| <= u).
inline double viscosityImpulse(double u, double q, double sigma, double beta, double dt) {
  if (u <= 0.0) return 0.0;
  const double impulse = dt * (1.0 - q) * (sigma * u + beta * u * u);
  return impulse < u ? impulse : u;
}

/// Plastic rest-length update of Alg. 4 for one spring at distance r.
inline double plasticRestLength(double L, double r, double gamma, double alpha, double dt) {
  const double d = gamma * L;
  if (r > L + d) return L + dt * alpha * (r - L - d);
  if (r < L - d) return L - dt * alpha * (L - d - r);
  return L;
}

/// Pair average of a per-particle coefficient attribute (e.g. "clavet_linear_viscosity", written by
/// the thermal stage's curves), or the setting when the attribute is absent (empty span).
inline double pairCoefficient(std::span<const float> c, double setting, std::uint32_t a, std::uint32_t b) {
  return c.empty() ? setting : 0.5 * (double(c[a]) + double(c[b]));
}

/// Rest density of an ideal lattice (square in 2D, cubic in 3D) with the given spacing: what an
/// interior particle of a freshly filled block sees (Alg. 2 density, self excluded).
double latticeRestDensity(int dimension, double spacing, double radius);
/// The same lattice's near density, the sum of (1-q)^3 (Alg. 2's rho_near at rest).
double latticeNearDensity(int dimension, double spacing, double radius);

/// The gain of Alg. 2's relaxation at rest: the displacement it gives a particle per unit of
/// displacement toward its neighbours. Linearised, dq = -dr/h, so rho moves by sum 2(1-q) dr/h and
/// rho_near by sum 3(1-q)^2 dr/h, and the displacement dt^2 (P (1-q) + P_near (1-q)^2) by
/// dt^2 (2 k rho0 + 3 k_near rho_near0) / h dr. Near 1 the correction overshoots where a flow
/// compresses (docs/reliability.md has the runs that diverged).
inline double relaxationGain(const ClavetSettings& s, double nearRestDensity, double dt) {
  return dt * dt * (2.0 * s.stiffness * s.restDensity + 3.0 * s.nearStiffness * nearRestDensity) / s.radius;
}
/// The gain above which a scene is warned of (time.substeps to raise).
inline constexpr double kClavetGainLimit = 0.5;

extern template class ClavetModel<2>;
extern template class ClavetModel<3>;

}  // namespace molten
