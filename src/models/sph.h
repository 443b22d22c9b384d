#pragma once
// Incompressible SPH for viscous fluids in SI units:
//  - DFSPH (Bender & Koschier 2015, 2017): divergence-free and constant-density solves,
//  - implicit viscosity (Weiler, Koschier, Brand & Bender 2018, CGF 37(2)): matrix-free CG on
//    (M + dt L) v = M v*, block-Jacobi preconditioner, warm start from v*,
//  - boundary particles sampled from the colliders (Akinci et al. 2012), viscous wall coupling
//    scaled by the collider friction (0 free-slip, 1 no-slip),
//  - optional yield stress (Papanastasiou 1987 regularised Bingham),
//  - CFL-adaptive sub-steps inside step(dt); dt never depends on the viscosity.
#include <algorithm>
#include <array>
#include <cmath>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "core/collider.h"
#include "core/kernels.h"
#include "core/neighbor_grid.h"
#include "core/particles.h"
#include "models/sph_pairs.h"
#include "models/step_report.h"

namespace molten {

class ByteWriter;

/// How the DFSPH pressure systems are relaxed: Gauss-Seidel/SOR sweeps or BK17's Jacobi iterations.
enum class PressureSolver { GaussSeidel, Jacobi };

struct SphSettings {
  double radius = 0.1;               ///< h, m, > 0: kernel support (2 particle spacings typical)
  double particleSpacing = 0.05;     ///< m, > 0: the emitters' lattice spacing (CFL length)
  double restDensity = 1000.0;       ///< rho0, kg/m^3, > 0
  double viscosity = 1e3;            ///< mu, Pa s, >= 0: where particles carry no "viscosity"
  double cflNumber = 0.4;            ///< dt <= cfl spacing / v_max, (0, 1]
  double maxTimeStep = 0.02;         ///< s, > 0: upper bound of a sub-step
  double densityTolerance = 1e-3;    ///< mean relative compression after the density solve
  double divergenceTolerance = 1e-3; ///< mean dt Drho/Dt / rho0 after the divergence solve
  int maxPressureIterations = 100;
  double pressureRelaxation = 0.0;   ///< omega of the pressure updates, [0, 2); 0: automatic
                                     ///< (Gauss-Seidel: kGaussSeidelRelaxation; Jacobi: automaticRelaxation())
  PressureSolver pressureSolver = PressureSolver::GaussSeidel;
  bool divergenceSolve = true;       ///< DFSPH divergence-free solve (Alg. 2 of BK17)
  bool warmStart = true;             ///< pressure and viscosity solves start from the last sub-step's
  double viscosityTolerance = 1e-4;  ///< CG relative residual |r| / |b| (SPlisHSPlasH: 1e-2)
  int maxViscosityIterations = 1000;
  bool calibrateLaplacian = true;    ///< scale Weiler's Laplacian to be exact on the rest lattice
  double boundaryMargin = 0.5;       ///< m: the walls are sampled this far ahead of the fluid (they grow with it)
  double yieldStress = 0.0;          ///< tau0, Pa, >= 0: Bingham yield stress (0 = Newtonian)
  double regularisation = 100.0;     ///< Papanastasiou exponent m, s, > 0
  double maxViscosity = 1e7;         ///< Pa s: cap of the regularised effective viscosity
  std::array<bool, 3> periodic{};    ///< periodic axes (period: periodicMin..periodicMax)
  std::array<double, 3> periodicMin{}, periodicMax{};
  bool boundaryRegionSet = false;    ///< sample colliders inside boundaryMin..boundaryMax
  std::array<double, 3> boundaryMin{}, boundaryMax{};
};

/// The most lattice points of the particle spacing that the walls' sampled region may hold
/// (sampleBoundary; seconds of sampling): beyond it the region does not grow.
inline constexpr double kMaxWallRegionPoints = 2147483648.0;

/// Lattice points of `spacing` in the box lo..hi on its first `dimension` axes, rounded up (an
/// axis with lo > hi counts once): infinite or NaN for a box with an infinite side.
template <class Point>
double wallRegionPoints(int dimension, const Point& lo, const Point& hi, double spacing) {
  double points = 1.0;
  for (int k = 0; k < dimension; ++k)
    if (lo[k] <= hi[k]) points *= (hi[k] - lo[k]) / spacing + 2.0;
  return points;
}

/// SOR omega of the Gauss-Seidel pressure sweeps. Converges for any omega in (0, 2) (the system is
/// symmetric positive semi-definite); near SOR's optimum 2 / (1 + sin(pi / N)) for columns N = 30-60
/// particles deep (docs/sph.md: sweeps per sub-step against omega).
inline constexpr double kGaussSeidelRelaxation = 1.9;

/// Jacobi omega for `radius / spacing`: wider kernels couple more neighbours, and the Jacobi
/// iteration needs a smaller omega to stay convergent (docs/sph.md, "Jacobi relaxation").
inline double automaticRelaxation(double radius, double spacing) {
  return std::min(1.5, 1.5 * std::pow(2.0 * spacing / radius, 1.6));
}

template <int D>
PeriodicBox<D> periodicBoxOf(const SphSettings& s) {
  PeriodicBox<D> box;
  for (int k = 0; k < D; ++k) {
    box.axis[k] = s.periodic[k];
    box.lo[k] = s.periodicMin[k];
    box.hi[k] = s.periodicMax[k];
  }
  return box;
}

/// Boundary particles (Akinci 2012): positions, volumes, the collider each samples, or
/// kFrozenParticle for a lava particle that walls the free ones in (solid, or an inlet's).
template <int D>
struct SphBoundary {
  static constexpr std::uint32_t kFrozenParticle = 0xffffffffu;
  std::vector<Vec<D>> x;
  std::vector<double> volume;        ///< V_b = 1 / sum_k W_bk, m^D (a frozen particle: its rest volume)
  std::vector<std::uint32_t> collider;
  std::vector<double> depth;         ///< m behind the collider's surface (rigid motion keeps it); 0: frozen.
                                     ///< The Morris factor reads it, so every sample has one.
  std::vector<double> areaScale;     ///< surface per lattice area a sample stands for (heightfield columns: > 1);
                                     ///< computeBoundaryVolumes folds it into the volumes and releases it
  bool sampled = false;
  Vec<D> regionLo{}, regionHi{};     ///< the lattice region sampled (sampleBoundary)
  bool regionGrows = false;          ///< the region follows the fluid (boundaryCoversFluid); false: the scene's
                                     ///< boundary_min/max, or a checkpoint of before the region was kept
  /// Samples of moving bodies by index, and where each lies in its body's frame: they are put at
  /// the body's pose every sub-step, so they never drift off it (empty: none, or an older checkpoint).
  std::vector<std::uint32_t> bodyIndex;
  std::vector<Vec<D>> bodyFrame;
  bool frozen(std::size_t b) const { return collider[b] == kFrozenParticle; }
  /// Puts the moving bodies' samples where their bodies were `lag` seconds before their present
  /// poses; false without body frames.
  bool follow(std::span<const Collider<D>> colliders, double lag);
  /// A checkpoint's samples without body frames: moved by their bodies' velocities over dt.
  void moveWithoutFrames(std::span<const Collider<D>> colliders, double dt);
};

/// Per-sub-step scratch, recomputed from the particle set every sub-step (never permuted).
template <int D>
struct SphScratch {
  double latticeSum = 1.0;           ///< c of SphModel::latticeSum()
  double laplacianCalibration = 1.0; ///< of SphModel::laplacianCalibration()
  std::vector<double> volume;        ///< V_i = m_i / (rho0 c): rest volume, lattice-corrected
  std::vector<double> pressureDenominator;
  std::vector<double> paddedVelocity;    ///< PaddedVec3 storage of the AVX2 kernels: the sweeps' velocities, the CG's direction
  std::vector<Vec<D>> boundaryGradient;  ///< per particle with wall pairs (SphPairs::wallIndex): sum over them of V_b gradW_ib
  std::vector<double> boundaryRate;      ///< the same particles: sum over wall pairs of V_b gradW_ib . v_b
  /// G_i (boundaryGradient) of fluid particle i, zero without wall pairs.
  Vec<D> wallGradient(const SphPairs<D>& pairs, std::uint32_t i) const {
    const std::uint32_t b = pairs.wallIndex[i];
    return b == SphPairs<D>::kNoWalls ? Vec<D>{} : boundaryGradient[b];
  }
  /// c_i (boundaryRate) of fluid particle i, zero without wall pairs.
  double wallVelocityRate(const SphPairs<D>& pairs, std::uint32_t i) const {
    const std::uint32_t b = pairs.wallIndex[i];
    return b == SphPairs<D>::kNoWalls ? 0.0 : boundaryRate[b];
  }
  std::vector<double> kappa;         ///< a Jacobi iteration's kappa
  /// The solve's summed kappa: the warm start's array itself (in kappa's form during the solve,
  /// stored back in the warm start's at its end), or ownKappaSum where there is no warm start.
  std::span<double> kappaSum;
  std::vector<double> ownKappaSum;
  std::vector<double> blockError;    ///< per cell block of one colour: the Gauss-Seidel sweep's error sum
  std::vector<Vec<D>> boundaryVelocity;  ///< per wall particle; empty where every wall is a collider at rest
  std::vector<double> viscosity;     ///< effective mu_i, Pa s
  /// The walls' part of the D x D diagonal block of M + dt L (symmetric: D(D+1)/2 entries), for
  /// the particles with wall pairs only (at SphPairs::wallIndex).
  std::vector<double> wallBlock;
  std::vector<float> blockInverse;   ///< the inverse of the whole diagonal block (the preconditioner), packed as wallBlock
  std::vector<Vec<D>> residual, direction, product;  ///< the CG's vectors (residual: b first)
};

/// Bytes the model holds, by structure (vector capacities; the pair builder's grid: its neighbour
/// lists and per-point arrays, estimated from their sizes).
struct SphMemory {
  std::size_t pairs = 0;     ///< SphPairs: gradW_ij and j per pair, CSR offsets, densities
  std::size_t scratch = 0;   ///< per-particle scratch of the solves
  std::size_t builder = 0;   ///< the pair builder: points, sources, grid (its lists also hold the CG's pair weights)
  std::size_t boundary = 0;  ///< boundary samples (and the walls' copy with frozen particles)
  std::size_t warm = 0;      ///< warm starts
  std::size_t total() const { return pairs + scratch + builder + boundary + warm; }
};

/// Solver state carried from one sub-step to the next (warm starts), one entry per particle of the
/// layout (ParticleSet::layoutVersion) it was built for; saved in checkpoints so a resume is exact.
/// The entries carry their particles' ids, so they follow emission and removal: a particle keeps
/// its pressure when others are added or taken away, and a new one starts from zero.
template <int D>
struct SphWarmStart {
  std::uint64_t layout = ~std::uint64_t(0);
  std::vector<double> pressure;      ///< summed density-solve kappa
  std::vector<double> divergence;    ///< summed divergence-solve kappa times dt
  std::vector<Vec<D>> viscousChange; ///< v^{n+1} - v* of the last viscosity solve
  std::vector<std::uint32_t> id;     ///< the particle of each entry (empty: not known, e.g. an old checkpoint)
  std::uint32_t nextId = 0;          ///< the particle set's next id when the entries were laid out
  /// Follows a reorder of the particle set (new k = old order[k]) that gave it layoutVersion.
  void permute(std::span<const std::uint32_t> order, std::uint64_t layoutBefore, std::uint64_t layoutVersion);
  /// Lays the entries out for the particle set's current layout: kept by id where it changed,
  /// zero for particles they do not hold.
  void follow(const ParticleSet<D>& particles);
};

/// One DFSPH pressure solve: BK17 Alg. 2 (divergence-free: dt Drho/Dt) or Alg. 3 (constant density).
struct PressureSolve {
  bool divergence = false;
  double dt = 0.0;               ///< s
  double tolerance = 1e-3;       ///< mean relative error to stop at
  int maxIterations = 100;
  double relaxation = 1.0;       ///< omega of the updates
  std::span<double> warm = {};   ///< in: the last solve's kappa (times dt for divergence); out: this one's; empty: cold start
  bool warmApplied = false;      ///< warmStartPressure already applied `warm`
};
/// What a solve did: iterations (Jacobi iterations, Gauss-Seidel sweeps, CG iterations) and its final
/// error (mean relative compression or divergence; the CG's relative residual).
struct SolveResult {
  int iterations = 0;
  double error = 0.0;
};
/// One Weiler 2018 implicit viscosity solve: (M + dt L) v = M v* by preconditioned CG.
template <int D>
struct ViscositySolve {
  double radius = 0.1;           ///< h, m: the kernel support
  double dt = 0.0;               ///< s
  double tolerance = 1e-4;       ///< CG relative residual |r| / |b|
  int maxIterations = 1000;
  std::span<Vec<D>> warm = {};   ///< in: the last viscous change v^{n+1} - v*; out: this one's; empty: start from v*
  PeriodicBox<D> box = {};       ///< the pairs' periodic box (their offsets are taken from the positions)
};
template <int D>
class SphModel {
 public:
  explicit SphModel(const SphSettings& settings);

  /// Advances by dt in CFL sub-steps (each <= dt and <= maxTimeStep). Solid particles (state 1 of
  /// the thermal stage) do not move, and particles in a vent's inflow zone (inlet 1) move at their
  /// velocity: both join the boundary particles, with their rest volumes, as no-slip walls of the
  /// free ones (moved behind them first unless the caller's sort did).
  StepReport step(ParticleSet<D>& particles, std::span<const Collider<D>> colliders,
                  const Vec<D>& gravity, double dt);

  /// The particle set was reordered (spatial sort: new k = old order[k]); the warm starts follow.
  void permuted(std::span<const std::uint32_t> order, std::uint64_t layoutBefore, std::uint64_t layoutVersion) {
    warm_.permute(order, layoutBefore, layoutVersion);
  }
  /// Steps between spatial sorts: every step, as a step holds many CFL sub-steps and the
  /// Gauss-Seidel sweeps walk the particles block by block in memory order.
  static constexpr long sortInterval() { return 1; }
  /// Solid and inlet particles are walls (see step()); the sort puts them behind the free ones.
  static constexpr bool prescribedLast() { return true; }
  const SphSettings& settings() const { return settings_; }
  SphSettings& settings() { return settings_; }
  const SphBoundary<D>& boundary() const { return boundary_; }
  /// Sum of W over an ideal lattice of the particle spacing times spacing^D (the kernel's lattice
  /// normalisation c; rest volumes are m / (rho0 c) so a lattice has density exactly rho0).
  double latticeSum() const { return latticeSum_; }
  /// Solver state carried between steps (boundary particles, warm starts) for checkpoints; a
  /// resumed run continues bit for bit. loadState changes nothing and returns false on a mismatch.
  /// saveState writes into w (a checkpoint streamed to its file: no copy of the state).
  void saveState(ByteWriter& w) const;
  bool loadState(std::string_view bytes, const ParticleSet<D>& particles, std::size_t colliders);
  /// 1 / (response of Weiler's Laplacian to a unit quadratic shear on the rest lattice, averaged
  /// over an axis-aligned and a diagonal shear direction); see docs/sph.md.
  double laplacianCalibration() const { return laplacianCalibration_; }
  SphMemory memory() const;

 private:
  double cflTimeStep(const ParticleSet<D>& particles, std::span<const Collider<D>> colliders, const Vec<D>& gravity,
                     double remaining) const;
  void recordDensityError(StepReport& report) const;
  /// The divergence or density solve with this sub-step's pressure solver.
  SolveResult pressureSolve(const PressureSolve& solve, std::span<Vec<D>> v);
  void subStep(ParticleSet<D>& particles, std::size_t molten, std::span<const Collider<D>> colliders,
               const Vec<D>& gravity, double dt, StepReport& report);
  // The stages of subStep, in its order (sph.cpp cites each).
  const SphBoundary<D>& densitiesAndFactors(const ParticleSet<D>& particles, std::size_t molten,
                                            std::span<const Collider<D>> colliders, StepReport& report);
  void chooseSolver();
  void divergenceFreeSolve(std::span<Vec<D>> v, double dt, StepReport& report);
  SolveResult nonPressureForces(const ParticleSet<D>& particles, const SphBoundary<D>& walls,
                                std::span<const Collider<D>> colliders, const Vec<D>& gravity, double dt,
                                std::span<Vec<D>> v, StepReport& report);
  SolveResult densitySolve(std::span<Vec<D>> v, double dt, StepReport& report);
  void advect(ParticleSet<D>& particles, std::size_t molten, std::span<const Collider<D>> colliders, double dt);
  void classifyFailure(const SolveResult& viscous, const SolveResult& density, StepReport& report) const;
  void sampleWallsAhead(const ParticleSet<D>& particles, std::span<const Collider<D>> colliders);
  /// The walls of this sub-step: the collider samples, and the prescribed particles [molten, size)
  /// at their velocities (solids at rest, inlets at the exit velocity).
  const SphBoundary<D>& gatherWalls(const ParticleSet<D>& particles, std::size_t molten,
                                    std::span<const Collider<D>> colliders);

  SphSettings settings_;
  CubicSplineKernel<D> kernel_;
  double latticeSum_ = 1.0;
  double laplacianCalibration_ = 1.0;
  bool gaussSeidel_ = true;          ///< this sub-step's pressure solver (Jacobi where masses differ)
  double relaxation_ = 1.0;          ///< and its omega
  SphBoundary<D> boundary_;
  SphBoundary<D> walls_;             ///< boundary_ plus the frozen particles (when there are any)
  SphPairs<D> pairs_;
  PairBuilder<D> builder_;
  SphScratch<D> scratch_;
  SphWarmStart<D> warm_;
  double bodyLag_ = 0.0;  ///< s from the present sub-step's end to the step's end (the bodies' poses)
};

// Sub-steps (free functions, exposed for tests and other compositions).

/// Samples the colliders' solid side within h of their surfaces on layers at (l + 1/2) spacing,
/// within boundary_margin of the fluid and of the region sampled before (the walls only grow).
template <int D>
void sampleBoundary(std::span<const Collider<D>> colliders, std::span<const Vec<D>> fluid,
                    const SphSettings& s, SphBoundary<D>& boundary);
/// Whether the sampled region holds every wall sample that the fluid's kernels reach and the
/// samples those reach in turn (their volumes' neighbourhoods); false: sample again.
template <int D>
bool boundaryCoversFluid(std::span<const Collider<D>> colliders, std::span<const Vec<D>> fluid,
                         const SphSettings& s, const SphBoundary<D>& boundary);
/// Akinci 2012 eq. 4: V_b = 1 / sum_k W_bk over boundary particles (periodic images included).
template <int D>
void computeBoundaryVolumes(SphBoundary<D>& boundary, const SphSettings& s, const CubicSplineKernel<D>& W);
/// rho_i / rho0 = sum_j V_j W_ij (fluid and boundary: SphPairs::density), and the DFSPH denominators.
template <int D>
void computeDensities(const SphPairs<D>& pairs, const SphBoundary<D>& boundary, SphScratch<D>& scratch);
/// DFSPH pressure solve by BK17's Jacobi iterations (Alg. 2 and 3).
template <int D>
SolveResult solvePressure(const SphPairs<D>& pairs, const PressureSolve& solve, std::span<Vec<D>> v,
                          SphScratch<D>& scratch);
/// The same system by projected Gauss-Seidel / SOR sweeps (relaxation = omega) over the colours of
/// grid's cell blocks (the pair builder's grid: fluid particle i is its point i); periodic: serial.
/// Needs equal rest volumes (g_ji = -g_ij); SphModel falls back to solvePressure otherwise.
/// Warm start WarmStartMode::Full. Iterations are sweeps; error is the mean e_i met in the last sweep.
template <int D>
SolveResult solvePressureGS(const SphPairs<D>& pairs, const NeighborGrid<D>& grid, bool periodic,
                            const PressureSolve& solve, std::span<Vec<D>> v, SphScratch<D>& scratch);
/// How a pressure solve starts from the last sub-step's summed kappa. Halved: BK17 Sec. 4.4 and
/// SPlisHSPlasH, half of it where the particle is predicted compressed, for the Jacobi iterations,
/// whose increments are never negative (the halving keeps the sum from ratcheting up). Full: all
/// of it everywhere, for the Gauss-Seidel sweeps, which project the summed kappa itself onto
/// kappa >= 0 and so lower it again where it is too large (accumulated impulses, as in contact
/// solvers).
enum class WarmStartMode { Halved, Full };
/// The warm start of a pressure solve on its own (scratch.kappaSum = the applied kappa, in `warm`
/// itself), so that a step can apply the last pressure before other sub-steps; then
/// solvePressure(..., warmApplied) with the same `warm`.
template <int D>
void warmStartPressure(bool divergence, const SphPairs<D>& pairs, std::span<Vec<D>> v, double dt,
                       SphScratch<D>& scratch, std::span<double> warm, WarmStartMode mode);
/// Effective viscosity per particle: the "viscosity" attribute or the constant, plus the yield term
/// of the "yield_stress" attribute or the constant, at the strain rate of the velocities v (wall
/// pairs with the velocities the viscosity solve gives the boundary particles).
template <int D>
void computeViscosities(const ParticleSet<D>& p, const SphPairs<D>& pairs, const SphBoundary<D>& boundary,
                        std::span<const Collider<D>> colliders, const SphSettings& s,
                        std::span<const Vec<D>> v, SphScratch<D>& scratch);
/// Weiler 2018 implicit viscosity solve on v (in: v*, out: v^{n+1}). Its pair weights (dt g_ij,
/// float) are kept in `words`, those of the build that made `pairs`.
template <int D>
SolveResult solveViscosity(const ParticleSet<D>& p, const SphPairs<D>& pairs, const PairWords<D>& words,
                           const SphBoundary<D>& boundary,
                           std::span<const Collider<D>> colliders, const ViscositySolve<D>& solve, std::span<Vec<D>> v,
                           SphScratch<D>& scratch);

/// Weiler's Laplacian of v = t (n.x)^2 / 2 (exact answer t, t perpendicular to n) at a site of the
/// lattice, dotted with t (no calibration applied).
template <int D>
double laplacianLatticeResponse(const CubicSplineKernel<D>& W, double spacing, const Vec<D>& t, const Vec<D>& n);

extern template class SphModel<2>;
extern template class SphModel<3>;

}  // namespace molten
