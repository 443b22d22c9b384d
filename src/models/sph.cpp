#include "models/sph.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <utility>

#include "core/lattice.h"
#include "core/attributes.h"
#include "core/byte_stream.h"
#include "core/parallel.h"

namespace molten {
namespace {

/// pushOut against the body where it was `lag` seconds before its present pose (a sub-step ends
/// that long before the step, whose end pose the body holds): the point is moved along with the
/// body instead (exact for a translation, first order in a turn).
template <int D>
std::optional<Vec<D>> pushOutAt(const Collider<D>& c, Vec<D>& x, double tolerance, double lag) {
  if (lag <= 0.0 || c.stillNow())
    return pushOut(c, x, 0.0, tolerance);
  const Vec<D> shift = c.velocityAt(x) * lag;
  Vec<D> y = x + shift;
  const std::optional<Vec<D>> N = pushOut(c, y, 0.0, tolerance);
  if (N) x = y - shift;
  return N;
}

/// Keeps particles from leaking through a collider (a safety net behind the boundary particles,
/// which do the physics): a particle more than `tolerance` behind a surface is put back onto it
/// and its approaching normal velocity removed. Shallower crossings are left to the boundary
/// pressure: projecting them pins edge particles on the surface, half a spacing from the first
/// wall layer, where the boundary pressure then compresses them.
template <int D>
void projectOutOfColliders(std::span<Vec<D>> x, std::span<Vec<D>> v, std::span<const Collider<D>> colliders,
                           double tolerance, double lag) {
  if (colliders.empty()) return;
  parallelFor(0, x.size(), [&](std::size_t i) {
    for (const Collider<D>& c : colliders) {
      const std::optional<Vec<D>> N = pushOutAt(c, x[i], tolerance, lag);
      if (!N) continue;
      const double vn = dot(v[i] - c.velocityAt(x[i]), *N);
      if (vn < 0.0) v[i] -= *N * vn;
    }
  }, 1024);
}

}  // namespace

// Sum over lattice neighbours x_j = -x_ij of 2(d+2) V (v_ij . x_ij) / (r^2 + 0.01 h^2) gradW_ij.
template <int D>
double laplacianLatticeResponse(const CubicSplineKernel<D>& W, double spacing, const Vec<D>& t, const Vec<D>& n) {
  const double V = std::pow(spacing, D) / latticeKernelSum(W, spacing);
  Vec<D> sum{};
  forEachLatticeNode<D>(latticeReach(W.h, spacing), [&](int a, int b, int c) {
    const Vec<D> xj = latticeNode<D>(a, b, c, spacing);
    const Vec<D> vij = t * (-0.5 * dot(n, xj) * dot(n, xj)), xij = -xj;
    const double r2 = squaredNorm(xij);
    sum += xij * (2.0 * (D + 2) * V * dot(vij, xij) / (r2 + 0.01 * W.h * W.h) * kernelDerivativeOverR(W, std::sqrt(r2)));
  });
  return dot(sum, t);
}

namespace {
template <int D>
double laplacianCalibrationOf(const CubicSplineKernel<D>& W, double spacing) {
  Vec<D> ex{}, ey{}, t{}, n{};
  ex[0] = 1.0; ey[1] = 1.0;
  t = (ex - ey) * std::sqrt(0.5);
  n = (ex + ey) * std::sqrt(0.5);
  const double axis = laplacianLatticeResponse(W, spacing, ex, ey), diagonal = laplacianLatticeResponse(W, spacing, t, n);
  return 2.0 / (axis + diagonal);
}
}  // namespace

template <int D>
SphModel<D>::SphModel(const SphSettings& settings)
    : settings_(settings), kernel_{settings.radius},
      latticeSum_(latticeKernelSum(kernel_, settings.particleSpacing)),
      laplacianCalibration_(settings.calibrateLaplacian ? laplacianCalibrationOf(kernel_, settings.particleSpacing) : 1.0) {}

// CFL condition (BK17 Sec. 6): dt <= cfl spacing / v_max, with v_max including what gravity adds
// over the step; split the remaining frame time evenly. The viscosity never enters.
template <int D>
double SphModel<D>::cflTimeStep(const ParticleSet<D>& p, std::span<const Collider<D>> colliders, const Vec<D>& g,
                                double remaining) const {
  double vmax = std::sqrt(maxSpeedSquared<D>(p.velocities(), p.positions()));
  // A moving body may not sweep more of a spacing into the fluid in a sub-step than the fluid moves:
  // its translation, and each of its samples' speeds (turning bodies) once it has them.
  for (const Collider<D>& c : colliders) vmax = std::max(vmax, norm(c.velocity));
  for (const std::uint32_t b : boundary_.bodyIndex)
    vmax = std::max(vmax, norm(colliders[boundary_.collider[b]].velocityAt(boundary_.x[b])));
  const double cap = std::min(remaining, settings_.maxTimeStep);
  const double speed = vmax + norm(g) * cap;
  double dt = speed > 0.0 ? std::min(cap, settings_.cflNumber * settings_.particleSpacing / speed) : cap;
  if (!std::isfinite(dt)) return cap;
  const double pieces = std::ceil(remaining / dt - 1e-9);
  return remaining / std::max(pieces, 1.0);
}

// Akinci 2012's walls, sampled ahead of the fluid and again when it nears the sampled region's
// edge: a flow that travels keeps its walls, and a tank is sampled only where the fluid goes.
template <int D>
void SphModel<D>::sampleWallsAhead(const ParticleSet<D>& p, std::span<const Collider<D>> colliders) {
  const auto x = p.positions();
  if (boundary_.sampled && (colliders.empty() ? boundary_.x.empty() : boundaryCoversFluid<D>(colliders, x, settings_, boundary_)))
    return;
  sampleBoundary<D>(colliders, x, settings_, boundary_);
  computeBoundaryVolumes(boundary_, settings_, kernel_);
}

// Frozen particles wall the molten ones in with the rest volume they had as fluid, so the density
// sum across the molten-solid contact is that of the fluid's own lattice (no compression step).
template <int D>
const SphBoundary<D>& SphModel<D>::gatherWalls(const ParticleSet<D>& p, std::size_t molten,
                                               std::span<const Collider<D>> colliders) {
  const SphBoundary<D>* walls = &boundary_;
  if (molten < p.size()) {
    walls_.x = boundary_.x;
    walls_.volume = boundary_.volume;
    walls_.collider = boundary_.collider;
    walls_.depth = boundary_.depth;
    const auto x = p.positions();
    const auto m = p.masses();
    for (std::size_t i = molten; i < p.size(); ++i) {
      walls_.x.push_back(x[i]);
      walls_.volume.push_back(m[i] / (settings_.restDensity * latticeSum_));
      walls_.collider.push_back(SphBoundary<D>::kFrozenParticle);
      walls_.depth.push_back(0.0);
    }
    walls = &walls_;
  }
  // Walls all at rest (collider samples of still colliders, no prescribed particles): the solves
  // read the colliders' zero velocities, and no per-sample copy is kept (24 B a sample).
  const bool still = walls == &boundary_ && std::all_of(colliders.begin(), colliders.end(), [](const Collider<D>& c) {
    return c.stillNow();
  });
  if (still) {
    std::vector<Vec<D>>().swap(scratch_.boundaryVelocity);
    return *walls;
  }
  scratch_.boundaryVelocity.resize(walls->x.size());
  const std::size_t samples = boundary_.x.size();
  const auto v = p.velocities();
  for (std::size_t b = 0; b < walls->x.size(); ++b)  // prescribed particles at their velocities
    scratch_.boundaryVelocity[b] = walls->frozen(b) ? v[molten + (b - samples)] : colliders[walls->collider[b]].velocityAt(walls->x[b]);
  return *walls;
}

// One DFSPH step (BK17 Alg. 1) with the implicit viscosity (Weiler 2018) as the non-pressure
// force, on the molten particles [0, molten).
template <int D>
void SphModel<D>::subStep(ParticleSet<D>& p, std::size_t molten, std::span<const Collider<D>> colliders,
                          const Vec<D>& g, double dt, StepReport& report) {
  const auto v = p.velocities().first(molten);
  sampleWallsAhead(p, colliders);
  boundary_.follow(colliders, bodyLag_);  // moving bodies' samples where the bodies are at this sub-step's end
  const SphBoundary<D>& walls = densitiesAndFactors(p, molten, colliders, report);
  chooseSolver();
  warm_.follow(p);
  if (settings_.divergenceSolve) divergenceFreeSolve(v, dt, report);
  const SolveResult viscous = nonPressureForces(p, walls, colliders, g, dt, v, report);
  const SolveResult density = densitySolve(v, dt, report);
  advect(p, molten, colliders, dt);
  classifyFailure(viscous, density, report);
}

// BK17 Alg. 1 lines 1-2: neighbourhoods at x^n, densities rho_i = sum_j V_j W_ij over fluid and
// walls (Akinci 2012) and the DFSPH factors.
template <int D>
const SphBoundary<D>& SphModel<D>::densitiesAndFactors(const ParticleSet<D>& p, std::size_t molten,
                                                       std::span<const Collider<D>> colliders, StepReport& report) {
  const SphBoundary<D>& walls = gatherWalls(p, molten, colliders);
  scratch_.latticeSum = latticeSum_;
  scratch_.laplacianCalibration = laplacianCalibration_;
  scratch_.volume.resize(molten);
  const auto m = p.masses();
  for (std::size_t i = 0; i < molten; ++i) scratch_.volume[i] = m[i] / (settings_.restDensity * latticeSum_);
  builder_.build(p.positions().first(molten), walls.x, periodicBoxOf<D>(settings_), kernel_, pairs_, scratch_.volume,
                 walls.volume);
  computeDensities(pairs_, walls, scratch_);
  recordDensityError(report);
  return walls;
}

// Gauss-Seidel needs g_ji = -g_ij, i.e. equal rest volumes (one particle mass); else Jacobi.
template <int D>
void SphModel<D>::chooseSolver() {
  const SphSettings& s = settings_;
  const auto [vLo, vHi] = std::minmax_element(scratch_.volume.begin(), scratch_.volume.end());
  gaussSeidel_ = s.pressureSolver == PressureSolver::GaussSeidel &&
                 (vLo == scratch_.volume.end() || *vHi - *vLo <= 1e-12 * *vHi);
  relaxation_ = s.pressureRelaxation > 0.0 ? s.pressureRelaxation
                : gaussSeidel_               ? kGaussSeidelRelaxation
                                             : automaticRelaxation(s.radius, s.particleSpacing);
}

// BK17 Alg. 1 line 3 (Alg. 2): make v^n divergence-free.
template <int D>
void SphModel<D>::divergenceFreeSolve(std::span<Vec<D>> v, double dt, StepReport& report) {
  const SphSettings& s = settings_;
  PressureSolve solve{true, dt, s.divergenceTolerance, s.maxPressureIterations, relaxation_};
  if (s.warmStart) solve.warm = std::span<double>(warm_.divergence).first(v.size());
  report.divergenceIterations += pressureSolve(solve, v).iterations;
}

// BK17 Alg. 1 lines 4-5: gravity explicitly, viscosity implicitly (Weiler 2018). The yield stress's
// effective viscosity (Papanastasiou 1987) comes from the strain rate of v^n, the last solved
// velocity (lagged one step, as in Shao & Lo 2003): a deposit at rest then has the plug viscosity;
// the predicted v* carries g dt against the no-slip walls and would never come to rest.
template <int D>
SolveResult SphModel<D>::nonPressureForces(const ParticleSet<D>& p, const SphBoundary<D>& walls,
                                           std::span<const Collider<D>> colliders, const Vec<D>& g, double dt,
                                           std::span<Vec<D>> v, StepReport& report) {
  const SphSettings& s = settings_;
  const std::size_t molten = v.size();
  computeViscosities<D>(p, pairs_, walls, colliders, s, std::span<const Vec<D>>(v.data(), v.size()), scratch_);
  parallelFor(0, molten, [&](std::size_t i) { v[i] += g * dt; }, 4096);
  // The last sub-step's pressure (the density solve's warm start) goes in with gravity, before the
  // viscosity solve, as in incremental pressure-correction schemes (Goda 1979; van Kan 1986): the
  // viscosity step then no longer carries the fluid's weight on the no-slip walls only for the
  // density solve to move it back (noise of about g dt at the walls).
  if (s.warmStart)
    warmStartPressure<D>(false, pairs_, v, dt, scratch_, std::span<double>(warm_.pressure).first(molten),
                         gaussSeidel_ ? WarmStartMode::Full : WarmStartMode::Halved);
  ViscositySolve<D> solve{s.radius, dt, s.viscosityTolerance, s.maxViscosityIterations};
  solve.box = periodicBoxOf<D>(s);
  if (s.warmStart) solve.warm = std::span<Vec<D>>(warm_.viscousChange).first(molten);
  const SolveResult viscous = solveViscosity(p, pairs_, builder_.words(), walls, colliders, solve, v, scratch_);
  report.viscosityIterations += viscous.iterations;
  report.viscosityResidual = std::max(report.viscosityResidual, viscous.error);
  return viscous;
}

// BK17 Alg. 1 line 7 (Alg. 3): constant density, from the pressure applied with gravity.
template <int D>
SolveResult SphModel<D>::densitySolve(std::span<Vec<D>> v, double dt, StepReport& report) {
  const SphSettings& s = settings_;
  PressureSolve solve{false, dt, s.densityTolerance, s.maxPressureIterations, relaxation_};
  if (s.warmStart) {
    solve.warm = std::span<double>(warm_.pressure).first(v.size());
    solve.warmApplied = true;
  }
  const SolveResult density = pressureSolve(solve, v);
  report.pressureIterations += density.iterations;
  report.pressureResidual = std::max(report.pressureResidual, density.error);
  return density;
}

// BK17 Alg. 1 line 8: x^{n+1} = x^n + dt v^{n+1}; the prescribed particles (inlets) and the
// collider samples move with their own velocities.
template <int D>
void SphModel<D>::advect(ParticleSet<D>& p, std::size_t molten, std::span<const Collider<D>> colliders, double dt) {
  const PeriodicBox<D> box = periodicBoxOf<D>(settings_);
  const auto x = p.positions();
  const auto v = p.velocities();
  parallelFor(0, molten, [&](std::size_t i) {
    x[i] += v[i] * dt;
    box.wrap(x[i]);
  }, 4096);
  projectOutOfColliders<D>(x.first(molten), v.first(molten), colliders, 0.5 * settings_.particleSpacing, bodyLag_);
  for (std::size_t i = molten; i < p.size(); ++i) x[i] += v[i] * dt;  // inlets move; solids are at rest
  // A body that runs into frozen lava shoves it ahead (crust pushed by a paddle): a solid left
  // inside would wall the fluid in a second time, over the body's own samples.
  const auto state = std::as_const(p).attribute(kState);
  if (!state.empty())
    for (std::size_t i = molten; i < p.size(); ++i)
      if (state[i] >= 0.5f)
        for (const Collider<D>& c : colliders)
          if (c.movesDuringRun()) pushOutAt(c, x[i], 0.5 * settings_.particleSpacing, bodyLag_);
  boundary_.moveWithoutFrames(colliders, dt);
}

template <int D>
void SphModel<D>::classifyFailure(const SolveResult& viscous, const SolveResult& density, StepReport& report) const {
  if (!std::isfinite(viscous.error) || viscous.error > settings_.viscosityTolerance * 1e6)
    report.failure = "the implicit viscosity solve diverged (CG residual not finite or growing)";
  else if (!std::isfinite(density.error) || density.error > 0.1)
    report.failure = "the density solve diverged (compression above 10 %)";
}

template <int D>
SolveResult SphModel<D>::pressureSolve(const PressureSolve& solve, std::span<Vec<D>> v) {
  if (gaussSeidel_)
    return solvePressureGS(pairs_, builder_.grid, periodicBoxOf<D>(settings_).any(), solve, v, scratch_);
  return solvePressure(pairs_, solve, v, scratch_);
}

template <int D>
void SphModel<D>::recordDensityError(StepReport& report) const {
  const std::size_t n = pairs_.density.size();
  if (n == 0) return;
  const double sum = parallelSum<double>(n, 0.0, [&](std::size_t i) { return std::max(pairs_.density[i] - 1.0, 0.0); });
  const double top = parallelMax(n, 0.0, [&](std::size_t i) { return pairs_.density[i] - 1.0; });
  report.maxDensityError = std::max(report.maxDensityError, top);
  report.meanDensityError = std::max(report.meanDensityError, sum / double(n));
}

template <int D>
StepReport SphModel<D>::step(ParticleSet<D>& particles, std::span<const Collider<D>> colliders,
                             const Vec<D>& gravity, double dt) {
  StepReport report;
  if (boundary_.depth.size() != boundary_.x.size()) {  // a checkpoint written before depths were kept
    boundary_.depth.resize(boundary_.x.size());
    for (std::size_t b = 0; b < boundary_.x.size(); ++b)
      boundary_.depth[b] = -colliders[boundary_.collider[b]].distance(boundary_.x[b]);
  }
  if (freePrefix(particles) != freeCount(particles)) {  // prescribed last (a caller without the sort)
    std::vector<std::uint32_t> order(particles.size());
    for (std::uint32_t k = 0; k < order.size(); ++k) order[k] = k;
    movePrescribedLast(particles, order);
    const std::uint64_t before = particles.layoutVersion();
    particles.permute(order);
    warm_.permute(order, before, particles.layoutVersion());
  }
  const std::size_t molten = freePrefix(particles);
  {
    const auto state = std::as_const(particles).attribute(kState);
    auto v = particles.velocities();
    for (std::size_t i = molten; i < particles.size(); ++i)  // solids are static
      if (!state.empty() && state[i] >= 0.5f) v[i] = Vec<D>{};
  }
  if (molten == 0) {  // nothing to solve: the inlets still move (the solids are at rest)
    auto x = particles.positions();
    const auto v = std::as_const(particles).velocities();
    for (std::size_t i = 0; i < particles.size(); ++i) x[i] += v[i] * dt;
  }
  double done = 0.0;
  report.dt = std::numeric_limits<double>::infinity();
  while (done < dt * (1.0 - 1e-12) && molten > 0) {
    const double subDt = cflTimeStep(particles, colliders, gravity, dt - done);
    bodyLag_ = std::max(0.0, dt - done - subDt);
    subStep(particles, molten, colliders, gravity, subDt, report);
    done += subDt;
    report.dt = std::min(report.dt, subDt);
    ++report.subSteps;
    if (report.failure) break;
  }
  if (report.subSteps == 0) report.dt = dt;
  if (report.subSteps > 0) {  // the last sub-step's density at its start, kg/m^3, into the cache
    auto rho = particles.addAttribute(kDensity, float(settings_.restDensity));
    parallelFor(0, particles.size(), [&](std::size_t i) {
      rho[i] = float(settings_.restDensity * (i < molten ? pairs_.density[i] : 1.0));
    }, 4096);
  }
  // A frozen particle's warm starts are stale when it melts again.
  if (warm_.pressure.size() == particles.size())
    for (std::size_t i = molten; i < particles.size(); ++i) {
      warm_.pressure[i] = warm_.divergence[i] = 0.0;
      warm_.viscousChange[i] = Vec<D>{};
    }
  report.particles = particles.size();
  report.meanNeighbors = molten == 0 ? 0.0 : double(pairs_.size()) / double(molten);
  const double top = maxSpeedSquared<D>(particles.velocities(), particles.positions());
  report.maxSpeed = std::sqrt(top);
  report.finite = std::isfinite(top) && report.failure == nullptr;
  return report;
}

namespace {
template <class... V>
std::size_t bytesOf(const V&... v) {
  return (std::size_t(0) + ... + (v.capacity() * sizeof(typename V::value_type)));
}
}  // namespace

template <int D>
SphMemory SphModel<D>::memory() const {
  SphMemory m;
  const SphScratch<D>& s = scratch_;
  m.pairs = bytesOf(pairs_.offset, pairs_.fluidEnd, pairs_.pair, pairs_.density, pairs_.wallIndex);
  m.scratch = bytesOf(s.volume, s.pressureDenominator, s.paddedVelocity, s.boundaryGradient,
                      s.boundaryRate, s.kappa, s.ownKappaSum, s.blockError, s.boundaryVelocity,
                      s.viscosity, s.wallBlock, s.blockInverse, s.residual, s.direction, s.product);
  // The grid: a neighbour per pair, per point its cell and sorted slot, and per
  // listed (fluid) point its list's start, chunk and count.
  m.builder = bytesOf(builder_.points, builder_.source) + builder_.grid.totalNeighbors() * sizeof(std::uint32_t) +
              (builder_.grid.pointCount() * 2 + pairs_.fluidCount * 3) * sizeof(std::uint32_t);
  m.boundary = bytesOf(boundary_.x, boundary_.volume, boundary_.collider, boundary_.depth, boundary_.areaScale,
                       boundary_.bodyIndex, boundary_.bodyFrame) +
               bytesOf(walls_.x, walls_.volume, walls_.collider, walls_.depth, walls_.areaScale);
  m.warm = bytesOf(warm_.pressure, warm_.divergence, warm_.viscousChange);
  return m;
}

template <int D>
void SphWarmStart<D>::permute(std::span<const std::uint32_t> order, std::uint64_t layoutBefore,
                              std::uint64_t layoutVersion) {
  if (layout != layoutBefore || pressure.size() != order.size()) return;  // follow() maps it by id
  auto gather = [&](auto& values) {
    auto old = values;
    for (std::size_t k = 0; k < order.size(); ++k) values[k] = old[order[k]];
  };
  gather(pressure);
  gather(divergence);
  gather(viscousChange);
  if (id.size() == order.size()) gather(id);
  layout = layoutVersion;
}

template <int D>
void SphWarmStart<D>::follow(const ParticleSet<D>& particles) {
  const std::size_t n = particles.size();
  const std::span<const std::uint32_t> ids = particles.ids();
  if (layout == particles.layoutVersion() && pressure.size() == n) {
    if (id.size() != n) id.assign(ids.begin(), ids.end());  // laid out for this layout: its ids
    return;
  }
  constexpr std::uint32_t kNew = ~std::uint32_t(0);
  std::vector<std::uint32_t> from(n, kNew);
  const std::size_t old = id.size() == pressure.size() ? id.size() : 0;
  // Emission appends ids >= nextId and removal keeps the order: one walk finds every entry.
  std::size_t k = 0;
  bool walked = true;
  for (std::size_t i = 0; i < n && old > 0; ++i) {
    if (ids[i] >= nextId) continue;
    while (k < old && id[k] != ids[i]) ++k;
    if (k == old) {
      walked = false;
      break;
    }
    from[i] = std::uint32_t(k++);
  }
  if (!walked) {  // any other change (a reorder it did not follow): by sorted ids
    std::vector<std::pair<std::uint32_t, std::uint32_t>> byId(old);
    for (std::size_t e = 0; e < old; ++e) byId[e] = {id[e], std::uint32_t(e)};
    std::sort(byId.begin(), byId.end());
    parallelFor(0, n, [&](std::size_t i) {
      const auto it = std::lower_bound(byId.begin(), byId.end(), std::pair{ids[i], std::uint32_t(0)});
      from[i] = it != byId.end() && it->first == ids[i] ? it->second : kNew;
    }, 4096);
  }
  auto carry = [&](auto& values, auto zero) {
    std::remove_reference_t<decltype(values)> out(n, zero);
    for (std::size_t i = 0; i < n; ++i)
      if (from[i] != kNew) out[i] = values[from[i]];
    values.swap(out);
  };
  carry(pressure, 0.0);
  carry(divergence, 0.0);
  carry(viscousChange, Vec<D>{});
  id.assign(ids.begin(), ids.end());
  nextId = particles.nextId();
  layout = particles.layoutVersion();
}

template <int D>
void SphModel<D>::saveState(ByteWriter& w) const {
  w.pod<std::uint8_t>(boundary_.sampled);
  w.array(std::span<const Vec<D>>(boundary_.x));
  w.array(std::span<const double>(boundary_.volume));
  w.array(std::span<const std::uint32_t>(boundary_.collider));
  w.array(std::span<const double>(warm_.pressure));
  w.array(std::span<const double>(warm_.divergence));
  w.array(std::span<const Vec<D>>(warm_.viscousChange));
  w.array(std::span<const double>(boundary_.depth));
  w.pod<std::uint8_t>(boundary_.regionGrows);
  w.pod(boundary_.regionLo);
  w.pod(boundary_.regionHi);
  w.array(std::span<const std::uint32_t>(warm_.id));
  w.pod(warm_.nextId);
  w.array(std::span<const std::uint32_t>(boundary_.bodyIndex));
  w.array(std::span<const Vec<D>>(boundary_.bodyFrame));
}

template <int D>
bool SphModel<D>::loadState(std::string_view bytes, const ParticleSet<D>& particles, std::size_t colliders) {
  if (bytes.empty()) return true;  // a checkpoint written before any step
  ByteReader r(bytes);
  std::uint8_t sampled = 0;
  SphBoundary<D> boundary;
  SphWarmStart<D> warm;
  if (!r.pod(sampled) || !r.array(boundary.x) || !r.array(boundary.volume) || !r.array(boundary.collider) ||
      !r.array(warm.pressure) || !r.array(warm.divergence) || !r.array(warm.viscousChange))
    return false;
  // Older states have no depths, and then no regions (their walls stay as sampled).
  std::uint8_t grows = 0;
  if (!r.done() && !r.array(boundary.depth)) return false;
  if (!r.done() && (!r.pod(grows) || !r.pod(boundary.regionLo) || !r.pod(boundary.regionHi))) return false;
  // Older states have no ids: their warm starts are laid out for the particles saved with them.
  const bool ids = !r.done();
  if (ids && (!r.array(warm.id) || !r.pod(warm.nextId))) return false;
  if (!r.done() && (!r.array(boundary.bodyIndex) || !r.array(boundary.bodyFrame))) return false;
  if (!r.done() || grows > 1) return false;
  boundary.regionGrows = grows != 0;
  if (!boundary.depth.empty() && boundary.depth.size() != boundary.x.size()) return false;
  const std::size_t nb = boundary.x.size();
  if (boundary.volume.size() != nb || boundary.collider.size() != nb) return false;
  if (boundary.bodyFrame.size() != boundary.bodyIndex.size() ||
      !std::all_of(boundary.bodyIndex.begin(), boundary.bodyIndex.end(), [&](std::uint32_t b) { return b < nb; }) ||
      !allFinite(boundary.bodyFrame))
    return false;
  const std::size_t nw = warm.pressure.size();
  if (ids ? warm.id.size() != nw : nw != 0 && nw != particles.size()) return false;
  if (warm.divergence.size() != nw || warm.viscousChange.size() != nw) return false;
  // What a sub-step indexes (the sample's collider) or divides by (its volume) is checked too.
  if (!std::all_of(boundary.collider.begin(), boundary.collider.end(), [&](std::uint32_t c) { return c < colliders; }) ||
      !std::all_of(boundary.volume.begin(), boundary.volume.end(), [](double V) { return std::isfinite(V) && V > 0.0; }) ||
      !allFinite(boundary.x) || !allFinite(boundary.depth) || !allFinite(warm.pressure) || !allFinite(warm.divergence) ||
      !allFinite(warm.viscousChange) || !allFinite(std::array{boundary.regionLo, boundary.regionHi}))
    return false;
  for (int k = 0; k < D && boundary.regionGrows; ++k)
    if (!(boundary.regionLo[k] <= boundary.regionHi[k])) return false;
  boundary.sampled = sampled != 0;
  const auto saved = particles.ids();
  if (!ids) {
    warm.id.assign(saved.begin(), saved.end());
    warm.nextId = particles.nextId();
  }
  // Laid out for exactly these particles, or mapped by id on the first sub-step.
  const bool aligned = nw == saved.size() && std::equal(saved.begin(), saved.end(), warm.id.begin(), warm.id.end());
  warm.layout = nw && aligned ? particles.layoutVersion() : ~std::uint64_t(0);
  boundary_ = std::move(boundary);
  warm_ = std::move(warm);
  return true;
}

template double laplacianLatticeResponse<2>(const CubicSplineKernel<2>&, double, const Vec<2>&, const Vec<2>&);
template double laplacianLatticeResponse<3>(const CubicSplineKernel<3>&, double, const Vec<3>&, const Vec<3>&);
template struct SphWarmStart<2>;
template struct SphWarmStart<3>;
template class SphModel<2>;
template class SphModel<3>;

}  // namespace molten
