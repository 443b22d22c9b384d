// Poiseuille start-up in a periodic 2D channel (lava_physics.md Sec. 4): the implicit viscosity
// of Weiler 2018 must give the analytic centreline at nu = 1, 1e2 and 1e4 m^2/s, the curves
// coinciding in tau = nu t / H^2, with dt from the CFL and the sampling interval only.
#include <gtest/gtest.h>

#include <cstdio>

#include "sph_fixtures.h"

namespace molten {
namespace {

struct Sample { double tau, reference; };
// u_c / (g H^2 / 8 nu) of the series solution (lava_physics.md Sec. 4).
constexpr Sample kReference[] = {{0.01, 0.0800}, {0.02, 0.1592}, {0.05, 0.3704},
                                 {0.1, 0.6154},  {0.2, 0.8566},  {0.5, 0.9926}};
constexpr double kTolerance = 0.03;
// h / spacing: Weiler's Laplacian on a lattice is anisotropic at h = 2 spacings (axis-aligned shear
// 0.65, diagonal shear 1.31 of the exact value; docs/sph.md); at h = 5 within +-0.6 % of its mean.
constexpr double kSupport = 5.0;
// Jacobi pressure updates need under-relaxation with this many neighbours (about 80 in 2D).
constexpr double kRelaxation = 0.5;

/// Runs the channel (H = 1, rho = 1, g = 1, walls no-slip) with `rows` particle rows (odd, so a
/// row lies on the centreline); returns u_c / (g H^2 / 8 nu) at the reference times.
void startUp(std::vector<double>& out, int rows, double nu, double dtau) {
  const double H = 1.0, s = H / rows, g = 1.0;
  SphSettings settings = test::sphSettings(s, 1.0, nu, kSupport);
  settings.pressureRelaxation = kRelaxation;
  settings.periodic = {true, false, false};
  settings.periodicMin = {0.0, 0.0, 0.0};
  settings.periodicMax = {H, 0.0, 0.0};
  SphModel<2> model(settings);
  ParticleSet<2> p;
  test::fillBox<2>(p, Vec2{{0.0, 0.0}}, Vec2{{H, H}}, s, 1.0);
  const std::vector<Collider<2>> walls = {test::plane<2>(Vec2{{0, 0}}, Vec2{{0, 1}}, 1.0),
                                          test::plane<2>(Vec2{{0, H}}, Vec2{{0, -1}}, 1.0)};
  const double dt = dtau * H * H / nu, scale = g * H * H / (8.0 * nu);
  int done = 0;
  for (const Sample& sample : kReference) {
    const int until = int(std::lround(sample.tau / dtau));
    for (; done < until; ++done) {
      const StepReport r = model.step(p, walls, Vec2{{g, 0.0}}, dt);
      ASSERT_TRUE(r.finite) << (r.failure ? r.failure : "non-finite") << " step " << done << " visc it "
                            << r.viscosityIterations << " res " << r.viscosityResidual << " p it "
                            << r.pressureIterations << " perr " << r.pressureResidual << " div it "
                            << r.divergenceIterations << " rho max " << r.maxDensityError;
    }
    double sum = 0.0;
    int count = 0;
    for (std::size_t i = 0; i < p.size(); ++i)
      if (std::abs(p.positions()[i][1] - 0.5 * H) < 0.25 * s) { sum += p.velocities()[i][0]; ++count; }
    out.push_back(sum / count / scale);
  }
}
std::vector<double> startUp(int rows, double nu, double dtau) {
  std::vector<double> out;
  startUp(out, rows, nu, dtau);
  return out;
}

void expectReference(const std::vector<double>& u, const char* label) {
  for (std::size_t k = 0; k < u.size(); ++k) {
    std::printf("%s tau %.2f: u_c %.4f reference %.4f (%+.2f %%)\n", label, kReference[k].tau, u[k],
                kReference[k].reference, 100.0 * (u[k] / kReference[k].reference - 1.0));
    EXPECT_NEAR(u[k] / kReference[k].reference, 1.0, kTolerance) << label << " at tau " << kReference[k].tau;
  }
}

TEST(SphPoiseuille, CentrelineMatchesSeriesAtThreeViscosities) {
  std::vector<std::vector<double>> curves;
  for (double nu : {1.0, 1e2, 1e4}) {
    curves.push_back(startUp(21, nu, 0.0025));
    expectReference(curves.back(), nu == 1.0 ? "nu=1" : nu == 1e2 ? "nu=1e2" : "nu=1e4");
  }
  for (std::size_t k = 0; k < curves[0].size(); ++k) {  // the same curve in tau
    EXPECT_NEAR(curves[1][k], curves[0][k], 1e-3 * curves[0][k]);
    EXPECT_NEAR(curves[2][k], curves[0][k], 1e-3 * curves[0][k]);
  }
}

TEST(SphPoiseuille, ErrorDoesNotGrowWithResolution) {
  const std::vector<double> coarse = startUp(21, 1.0, 0.0025), fine = startUp(31, 1.0, 0.0025);
  expectReference(fine, "31 rows");
  double eCoarse = 0.0, eFine = 0.0;
  for (std::size_t k = 0; k < coarse.size(); ++k) {
    eCoarse += std::pow(coarse[k] - kReference[k].reference, 2);
    eFine += std::pow(fine[k] - kReference[k].reference, 2);
  }
  std::printf("RMS error: 21 rows %.4f, 31 rows %.4f\n", std::sqrt(eCoarse / 6), std::sqrt(eFine / 6));
  EXPECT_LE(eFine, eCoarse * 1.05);
}

}  // namespace
}  // namespace molten
