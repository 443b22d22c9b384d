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

#include "scene/simulation.h"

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
// shallow-layer solution (0.391 m) by a resolution-dependent deficit: -17.8 % at s = 0.01, -14.1 %
// at 0.005 and -8.0 % at 0.0025 (docs/sph.md); the bounds hold the measured figures, the
// convergence test below holds the trend.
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

// Halving the spacing brings the run-out closer to the shallow-layer solution, and it still stops.
TEST(SphBingham, RunOutConvergesTowardTheShallowLayerSolution) {
  const Slump coarse = runSlump({}, 100), fine = runSlump({"particle_spacing=0.005"}, 100);
  print("s = 0.01", coarse, 0.01);
  print("s = 0.005", fine, 0.005);
  const double La = analyticRunOut();
  EXPECT_LT(std::abs(fine.front.back() - La), std::abs(coarse.front.back() - La) - 0.01);
  EXPECT_LT(std::abs(fine.front.back() / La - 1.0), 0.16);
  EXPECT_LT(fine.maxSpeed, 1e-3);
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

}  // namespace
}  // namespace molten
