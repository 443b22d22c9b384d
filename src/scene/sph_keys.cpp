#include "scene/sph_keys.h"

#include <fmt/format.h>

namespace molten {

const std::vector<FieldSpec<SphSettings>>& sphKeys() {
  using S = SphSettings;
  static const std::vector<FieldSpec<S>> table = {
      {"radius", &S::radius, "m", kPositive, "kernel support h", "2 x particle_spacing"},
      {"viscosity", &S::viscosity, "Pa s", Range{0.0, 1e9}, "dynamic viscosity mu; with a thermal section mu(T) per particle instead (an error here)"},
      {"cfl", &S::cflNumber, "1", Range{0.0, 1.0, true, false}, "dt <= cfl particle_spacing / v_max"},
      {"max_time_step", &S::maxTimeStep, "s", kPositive, "upper bound of a CFL sub-step"},
      {"density_tolerance", &S::densityTolerance, "1", Range{1e-7, 0.1}, "mean compression left by the density solve"},
      {"divergence_tolerance", &S::divergenceTolerance, "1", Range{1e-7, 0.1}, "mean dt Drho/Dt / rho0 left by the divergence solve"},
      {"max_pressure_iterations", &S::maxPressureIterations, "", Range{1, 10000}, "per solve and sub-step"},
      {"pressure_relaxation", &S::pressureRelaxation, "1", Range{0.0, 2.0, false, true}, "SOR / Jacobi omega; 0: automatic (Gauss-Seidel 1.9; Jacobi 1.5 (2 / (radius/spacing))^1.6, at most 1.5)"},
      {"pressure_solver",
       ChoiceField<S>{{"gauss_seidel", "jacobi"},
                      [](S& s, int v) { s.pressureSolver = PressureSolver(v); },
                      [](const S& s) { return int(s.pressureSolver); }},
       "", kAny, "DFSPH pressure iterations: coloured Gauss-Seidel/SOR sweeps (Jacobi where particle masses differ), or BK17's Jacobi"},
      {"divergence_solve", &S::divergenceSolve, "", kAny, "DFSPH divergence-free solve on"},
      {"warm_start", &S::warmStart, "", kAny, "start the pressure and viscosity solves from the previous sub-step's solution"},
      {"viscosity_tolerance", &S::viscosityTolerance, "1", Range{1e-12, 0.1}, "CG relative residual"},
      {"max_viscosity_iterations", &S::maxViscosityIterations, "", Range{1, 100000}, "CG iterations per sub-step"},
      {"calibrate_laplacian", &S::calibrateLaplacian, "", kAny, "scale Weiler's Laplacian to be exact on the rest lattice"},
      {"boundary_margin", &S::boundaryMargin, "m", kNonNegative, "the walls are sampled this far ahead of the fluid, and again as it nears their edge (at least 4 (h + spacing))", "20 x particle_spacing"},
      {"yield_stress", &S::yieldStress, "Pa", kNonNegative, "Bingham yield stress tau0 (Papanastasiou); 0 = Newtonian; with a thermal section tau0(T) per particle instead (an error here)"},
      {"regularisation", &S::regularisation, "s", kPositive, "Papanastasiou exponent m"},
      {"max_viscosity", &S::maxViscosity, "Pa s", kPositive, "cap of the effective (yield) viscosity"},
  };
  return table;
}

void readSphModel(const ObjectReader& r, int dimension, double particleSpacing, double density, bool thermal,
                  SphSettings& s) {
  if (thermal && r.has("viscosity"))
    r.fail("viscosity", "is unused next to a \"thermal\" section: each particle's mu(T, phi) comes from "
                        "thermal.material (viscosity_law, crystal_law); remove one of the two");
  if (thermal && r.has("yield_stress"))
    r.fail("yield_stress", "is unused next to a \"thermal\" section: each particle's tau0(T) comes from "
                           "thermal.material.yield_law; remove one of the two");
  s.particleSpacing = particleSpacing;
  s.restDensity = density;
  s.radius = 2.0 * particleSpacing;
  s.boundaryMargin = 20.0 * particleSpacing;  // scale-free: the samples' area follows the scene's size
  readFields<SphSettings>(r, s, sphKeys());
  if (s.radius < 1.5 * particleSpacing)
    r.fail("radius", fmt::format("must be at least 1.5 particle_spacing ({})", 1.5 * particleSpacing));
  if (r.has("boundary_min") != r.has("boundary_max"))
    r.fail("boundary_min", "give both boundary_min and boundary_max (m) or neither");
  if (r.has("boundary_min")) {
    s.boundaryRegionSet = true;
    s.boundaryMin = r.vector("boundary_min", dimension);
    s.boundaryMax = r.vector("boundary_max", dimension);
    for (int k = 0; k < dimension; ++k)
      if (!(s.boundaryMax[k] > s.boundaryMin[k])) r.fail("boundary_max", fmt::format("must exceed boundary_min on axis {}", k));
    const double points = wallRegionPoints(dimension, s.boundaryMin, s.boundaryMax, particleSpacing);
    if (!(points <= kMaxWallRegionPoints))
      r.fail("boundary_max", fmt::format("boundary_min..boundary_max holds {:.3g} lattice points of particle_spacing, more "
                                         "than the walls' limit of {:.3g}: give a smaller region (or leave both out: the "
                                         "walls then follow the fluid)", points, kMaxWallRegionPoints));
  }
}

}  // namespace molten
