// Bingham slump (scenes/bingham_slump_2d.json): a 0.1 x 0.2 m block of lava (rho = 2700, plastic
// viscosity 100 Pa s, tau0 = 200 Pa, Papanastasiou m = 1000 s) against a free-slip wall (the
// theory's symmetry plane) on a no-slip floor, released. Reference: the shallow-layer final shape of a Bingham fluid on a horizontal
// plane (Liu & Mei 1989, J. Fluid Mech. 207; Balmforth et al. 2000; Coussot, Rheometry of pastes,
// 2005): at rest the basal stress rho g h |h'| equals tau0, so h(x) = sqrt(2 tau0 (L - x)/(rho g)),
// the area per unit width q = int_0^L h dx = (2/3) sqrt(2 tau0/(rho g)) L^(3/2) and
// L = (3 q / (2 sqrt(2 tau0/(rho g))))^(2/3) (0.391 m here, height at the wall 0.077 m: L/h = 5,
// 7.7 spacings at s = 0.01). "Stopped" for a regularised model: unyielded material creeps at a rate
// below tau0 / (mu + tau0 m) ~ 1/m = 1e-3 /s, i.e. < 0.1 mm/s over the deposit's height.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <string>
#include <vector>

#include "sim/simulation.h"
#include "sph_fixtures.h"

namespace molten {
namespace {

const std::string kScene = std::string(MOLTEN_SOURCE_DIR) + "/scenes/bingham_slump_2d.json";

struct Slump {
  std::vector<double> front;  ///< max x per frame
  double quantileFront = 0.0; ///< 0.99 quantile of x at the end
  double maxSpeed = 0.0;      ///< at the end, m/s
  double seconds = 0.0;       ///< simulated time
};

Slump runSlump(const std::vector<std::string>& sets, int frames) {
  auto scene = loadScene(kScene, sets);
  EXPECT_TRUE(scene) << scene.error().message;
  Slump r;
  if (!scene) return r;
  Simulation<2> sim(scene.value());
  for (int f = 0; f < frames; ++f) {
    const FrameReport report = sim.advanceFrame();
    EXPECT_TRUE(report.finite) << (report.failure ? report.failure : "non-finite");
    double front = 0.0;
    for (const Vec2& x : sim.particles().positions()) front = std::max(front, x[0]);
    r.front.push_back(front);
  }
  std::vector<double> xs;
  for (const Vec2& x : sim.particles().positions()) xs.push_back(x[0]);
  std::sort(xs.begin(), xs.end());
  r.quantileFront = xs[std::size_t(std::ceil(0.99 * xs.size())) - 1];
  for (const Vec2& v : sim.particles().velocities()) r.maxSpeed = std::max(r.maxSpeed, norm(v));
  r.seconds = frames / 10.0;  // the scene's 10 fps
  return r;
}

double analyticRunOut() {
  const double tau0 = 200.0, rho = 2700.0, g = 9.81, q = 0.1 * 0.2;
  return std::pow(3.0 * q / (2.0 * std::sqrt(2.0 * tau0 / (rho * g))), 2.0 / 3.0);
}

void print(const char* what, const Slump& r, double spacing) {
  const double La = analyticRunOut();
  const std::size_t n = r.front.size();
  std::printf("%s at %.0f s: front max %.4f m (%+.1f %% of analytic %.4f m), 0.99 quantile %.4f m, "
              "moved %.2f spacings over the last 2 s, max speed %.2e m/s\n",
              what, r.seconds, r.front.back(), 100.0 * (r.front.back() / La - 1.0), La, r.quantileFront,
              (r.front[n - 1] - r.front[n - 21]) / spacing, r.maxSpeed);
}

// The yield stress is what holds the deposit back: the same block without it has spread farther.
TEST(SphBingham, YieldStressHoldsTheSlumpBack) {
  const Slump bingham = runSlump({}, 100);
  const Slump newtonian = runSlump({"model.yield_stress=0"}, 100);
  print("Bingham tau0 = 200 Pa", bingham, 0.01);
  print("Newtonian (tau0 = 0)", newtonian, 0.01);
  EXPECT_GT(newtonian.front.back(), bingham.front.back() + 0.1);  // measured 0.53 vs 0.32 m
  const std::size_t n = bingham.front.size();
  EXPECT_GT(newtonian.front[n - 1] - newtonian.front[n - 21], bingham.front[n - 1] - bingham.front[n - 21]);
}

// A yield-stress deposit comes to rest: after 15 s every particle moves slower than 1 mm/s and the
// front has stopped (less than a tenth of a spacing in the last 2 s). The run-out is short of the
// shallow-layer solution (0.391 m) by a resolution-dependent deficit: -15.0 % at s = 0.01; at 20 s
// -9.9 % at 0.005, -8.1 % at 0.0035 and -5.0 % at 0.0025 (docs/sph.md). This bound holds the
// coarse figure, the two-resolution test below the 10 %.
TEST(SphBingham, SlumpComesToRest) {
  const Slump r = runSlump({}, 150);
  print("Bingham s = 0.01", r, 0.01);
  const std::size_t n = r.front.size();
  EXPECT_LT(r.maxSpeed, 1e-3);
  EXPECT_LT(r.front[n - 1] - r.front[n - 21], 0.1 * 0.01);
  EXPECT_LT(std::abs(r.front.back() / analyticRunOut() - 1.0), 0.20);
}

// Over a decade of the Papanastasiou exponent (m = 1e3 and 1e4 s) the deposit is the same within 3 %.
TEST(SphBingham, RunOutDoesNotDependOnTheRegularisation) {
  const Slump a = runSlump({}, 150), b = runSlump({"model.regularisation=10000"}, 150);
  print("m = 1e3 s", a, 0.01);
  print("m = 1e4 s", b, 0.01);
  EXPECT_LT(std::abs(b.front.back() / a.front.back() - 1.0), 0.03);
  EXPECT_LT(b.maxSpeed, 1e-3);
}

// At two fine resolutions the run-out is within 10 % of the shallow-layer solution and the deposit
// is at rest by 20 s; the finer one is the closer (measured -8.1 % and -5.0 %).
TEST(SphBingham, RunOutWithinTenPercentAtTwoResolutions) {
  const Slump coarse = runSlump({"particle_spacing=0.0035", "time.frames=200"}, 200);
  const Slump fine = runSlump({"particle_spacing=0.0025", "time.frames=200"}, 200);
  print("s = 0.0035", coarse, 0.0035);
  print("s = 0.0025", fine, 0.0025);
  const double La = analyticRunOut();
  for (const Slump* r : {&coarse, &fine}) {
    EXPECT_LT(std::abs(r->front.back() / La - 1.0), 0.10);
    EXPECT_LT(r->maxSpeed, 1e-3);
  }
  EXPECT_LT(std::abs(fine.front.back() - La), std::abs(coarse.front.back() - La));
}

// A finite Bingham layer on a plane inclined at 20 degrees (gravity tilted; the same block scene with
// tau0 = 1000 Pa, the wall moved away): the critical thickness h_c = tau0 / (rho g sin theta) =
// 0.110 m. A 0.06 m layer stays put; a 0.2 m layer flows and its deposit thins to h_c (measured
// 0.107 m at the middle of the deposit, at rest, s = 0.01). At s = 0.005 it is 0.096 m (-13 %) and
// still moving at 0.9 mm/s after 10 s (docs/sph.md): this test holds one resolution only.
struct Layer {
  double middleThickness = 0.0, maxDisplacement = 0.0, maxSpeed = 0.0, length = 0.0;
};

Layer runLayer(double thickness, double spacing) {
  auto scene = loadScene(kScene, {"gravity=[3.3552,-9.2184]", "model.yield_stress=1000",
                                  "emitters.0.max=[0.3," + std::to_string(thickness) + "]", "colliders.1.point=[-1,0]",
                                  "model.boundary_min=[-0.2,-0.05]", "model.boundary_max=[2.5,0.4]",
                                  "particle_spacing=" + std::to_string(spacing)});
  EXPECT_TRUE(scene) << scene.error().message;
  Layer r;
  if (!scene) return r;
  Simulation<2> sim(scene.value());
  std::vector<Vec2> start;
  for (int f = 0; f < 100; ++f) {
    EXPECT_TRUE(sim.advanceFrame().finite);
    if (f == 0) start.assign(sim.particles().positions().begin(), sim.particles().positions().end());
  }
  const auto x = sim.particles().positions();
  double lo = 1e9, hi = -1e9;
  for (const Vec2& p : x) lo = std::min(lo, p[0]), hi = std::max(hi, p[0]);
  const double middle = 0.5 * (lo + hi);
  for (std::size_t i = 0; i < x.size(); ++i) {
    if (std::abs(x[i][0] - middle) < 3.0 * spacing) r.middleThickness = std::max(r.middleThickness, x[i][1] + 0.5 * spacing);
    r.maxDisplacement = std::max(r.maxDisplacement, norm(x[i] - start[i]));
    r.maxSpeed = std::max(r.maxSpeed, norm(sim.particles().velocities()[i]));
  }
  r.length = hi - lo;
  return r;
}

TEST(SphBingham, LayerOnAnInclineStopsAtTheCriticalThickness) {
  const double hc = 1000.0 / (2700.0 * 9.81 * std::sin(20.0 * std::numbers::pi / 180.0));
  const Layer thin = runLayer(0.06, 0.01), thick = runLayer(0.2, 0.01);
  std::printf("incline, h_c = %.4f m: 0.06 m layer moved %.2e m after frame 1 (max speed %.2e m/s); 0.2 m layer: "
              "deposit %.3f m long, %.4f m thick at its middle (%+.1f %% of h_c), max speed %.2e m/s\n",
              hc, thin.maxDisplacement, thin.maxSpeed, thick.length, thick.middleThickness,
              100.0 * (thick.middleThickness / hc - 1.0), thick.maxSpeed);
  EXPECT_LT(thin.maxDisplacement, 0.1 * 0.01);
  EXPECT_LT(thin.maxSpeed, 1e-3);
  EXPECT_GT(thick.length, 0.5);  // it flowed (0.3 m at the start)
  EXPECT_LT(std::abs(thick.middleThickness / hc - 1.0), 0.10);
  EXPECT_LT(thick.maxSpeed, 1e-3);
}

// The slump in 3D, axisymmetric: a cylinder (radius r0, height H0) released on a no-slip floor. At
// rest rho g h |dh/dr| = tau0 as in 2D, so h = sqrt(2 tau0 (R - r)/(rho g)), the volume
// V = int_0^R 2 pi r h dr = (8 pi / 15) sqrt(2 tau0/(rho g)) R^(5/2) and
// R = (15 V / (8 pi sqrt(2 tau0/(rho g))))^(2/5). One quarter is simulated, between two free-slip
// walls x = 0 and y = 0 (symmetry planes).
struct RadialSlump {
  double front = 0.0, quantileFront = 0.0, maxSpeed = 0.0, moved = 0.0, analytic = 0.0, seconds = 0.0;
  std::size_t particles = 0;
};

RadialSlump runRadialSlump(double spacing, double tau0, double r0, double H0, double seconds, double regularisation) {
  const double rho = 2700.0, g = 9.81;
  SphSettings st = test::sphSettings(spacing, rho, 100.0, 2.0);
  st.yieldStress = tau0;
  st.regularisation = regularisation;
  st.maxViscosity = 1e7;
  st.maxTimeStep = 0.01;
  st.viscosityTolerance = 1e-4;
  st.boundaryRegionSet = true;
  st.boundaryMin = {-0.05, -0.05, -0.05};
  st.boundaryMax = {0.4, 0.4, H0 + 0.05};
  SphModel<3> model(st);
  ParticleSet<3> p;
  ParticleSet<3> block;
  test::fillBox<3>(block, Vec3{{0.0, 0.0, 0.0}}, Vec3{{r0, r0, H0}}, spacing, rho);
  for (std::size_t i = 0; i < block.size(); ++i) {
    const Vec3& x = block.positions()[i];
    if (x[0] * x[0] + x[1] * x[1] < r0 * r0) p.add(x, Vec3{}, block.masses()[i]);
  }
  const std::vector<Collider<3>> walls = {test::plane<3>(Vec3{}, Vec3{{0.0, 0.0, 1.0}}, 1.0),
                                          test::plane<3>(Vec3{}, Vec3{{1.0, 0.0, 0.0}}, 0.0),
                                          test::plane<3>(Vec3{}, Vec3{{0.0, 1.0, 0.0}}, 0.0)};
  RadialSlump r;
  r.particles = p.size();
  auto radius = [&] {
    double R = 0.0;
    for (const Vec3& x : p.positions()) R = std::max(R, std::hypot(x[0], x[1]));
    return R;
  };
  const double dt = 0.1;
  double before = 0.0;
  for (double t = 0.0; t < seconds - 0.5 * dt; t += dt) {
    if (t >= seconds - 2.0 - 0.5 * dt && before == 0.0) before = radius();
    const StepReport report = model.step(p, walls, Vec3{{0.0, 0.0, -g}}, dt);
    EXPECT_TRUE(report.finite) << (report.failure ? report.failure : "non-finite");
    if (!report.finite) break;
  }
  r.front = radius();
  r.moved = r.front - before;
  std::vector<double> rs;
  for (const Vec3& x : p.positions()) rs.push_back(std::hypot(x[0], x[1]));
  std::sort(rs.begin(), rs.end());
  r.quantileFront = rs[std::size_t(std::ceil(0.99 * rs.size())) - 1];
  for (const Vec3& v : p.velocities()) r.maxSpeed = std::max(r.maxSpeed, norm(v));
  const double V = std::numbers::pi * r0 * r0 * H0;
  r.analytic = std::pow(15.0 * V / (8.0 * std::numbers::pi * std::sqrt(2.0 * tau0 / (rho * g))), 0.4);
  r.seconds = seconds;
  return r;
}

void print(const char* what, const RadialSlump& r, double spacing) {
  std::printf("3D Bingham slump, %s (%zu particles, a quarter) at %.0f s: radius max %.4f m (%+.1f %% of analytic "
              "%.4f m), 0.99 quantile %.4f m, moved %.2f spacings over the last 2 s, max speed %.2e m/s\n", what,
              r.particles, r.seconds, r.front, 100.0 * (r.front / r.analytic - 1.0), r.analytic, r.quantileFront,
              r.moved / spacing, r.maxSpeed);
}

// tau0 = 100 Pa, r0 = 0.05 m, H0 = 0.1 m: R = 0.124 m, 0.031 m high at the axis (3 and 6 spacings).
// Measured: -4.8 % (s = 0.01), -1.6 % (s = 0.005); m = 1e4 s changes neither by 0.1 %.
TEST(SphBingham, AxisymmetricSlumpStopsAtTheShallowLayerRadius) {
  const double tau0 = 100.0, r0 = 0.05, H0 = 0.1, seconds = 8.0;
  const RadialSlump coarse = runRadialSlump(0.01, tau0, r0, H0, seconds, 1e3);
  const RadialSlump stiff = runRadialSlump(0.01, tau0, r0, H0, seconds, 1e4);
  const RadialSlump fine = runRadialSlump(0.005, tau0, r0, H0, seconds, 1e3);
  print("s = 0.01", coarse, 0.01);
  print("s = 0.01, m = 1e4 s", stiff, 0.01);
  print("s = 0.005", fine, 0.005);
  for (const RadialSlump* r : {&coarse, &fine}) {
    EXPECT_LT(std::abs(r->front / r->analytic - 1.0), 0.10);
    EXPECT_LT(r->maxSpeed, 1e-3);  // at rest by 8 s
  }
  EXPECT_LT(std::abs(stiff.front / coarse.front - 1.0), 0.03);  // a decade of regularisation
  EXPECT_LT(stiff.maxSpeed, 1e-3);
  EXPECT_GT(coarse.front, 1.5 * r0);  // it did slump (from r0 = 0.05 m)
}

}  // namespace
}  // namespace molten
