#include "render/world.h"

#include <algorithm>
#include <cmath>

namespace molten {
namespace {

constexpr int kMaxMarchSteps = 384;  ///< a ray still marching after this many steps shows the sky
constexpr int kMaxBisections = 40;   ///< bound on halving a bracketed crossing
constexpr double kBracket = 0.05;    ///< halve the bracket to this share of the pixel footprint
constexpr double kMeshStepScale = 0.8;  ///< trilinear distance samples are not exactly 1-Lipschitz
constexpr double kUnbounded = 1e300;    ///< m, a slab without limits (terrain in x and y)

/// Largest |grad h| of the bilinear terrain: within a cell each slope component is a convex
/// combination of two edge differences, and outside the grid the surface is flatter still.
double maxSlope(const HeightGrid& g) {
  double s2 = 0.0;
  for (int j = 0; j + 1 < g.ny(); ++j)
    for (int i = 0; i + 1 < g.nx(); ++i) {
      const double sx = std::max(std::abs(g.node(i + 1, j) - g.node(i, j)), std::abs(g.node(i + 1, j + 1) - g.node(i, j + 1)));
      const double sy = std::max(std::abs(g.node(i, j + 1) - g.node(i, j)), std::abs(g.node(i + 1, j + 1) - g.node(i + 1, j)));
      s2 = std::max(s2, (sx * sx + sy * sy) / (g.cell() * g.cell()));
    }
  return std::sqrt(s2);
}

double stepScaleFor(const Collider<3>& c) {
  if (c.shape == ColliderShape::Heightfield) return 1.0 / std::sqrt(1.0 + std::pow(maxSlope(*c.terrain), 2));
  if (c.shape == ColliderShape::Mesh) return kMeshStepScale;
  return 1.0;
}

/// Where the ray is inside a shape's volume (enter <= exit).
struct Span {
  double enter, exit;
};

std::optional<Span> sphereSpan(const Vec3& center, double radius, const Vec3& o, const Vec3& d) {
  // |o + t d - c|^2 = r^2: a t^2 + 2 b t + c = 0.
  const Vec3 oc = o - center;
  const double a = dot(d, d), b = dot(oc, d), c = dot(oc, oc) - radius * radius;
  const double disc = b * b - a * c;
  if (!(disc >= 0.0)) return std::nullopt;
  const double root = std::sqrt(disc);
  return Span{(-b - root) / a, (-b + root) / a};
}

/// Slab test (Kay & Kajiya 1986).
std::optional<Span> boxSpan(const Vec3& lo, const Vec3& hi, const Vec3& o, const Vec3& d) {
  Span s{-kUnbounded, kUnbounded};
  for (int k = 0; k < 3; ++k) {
    if (d[k] == 0.0) {
      if (o[k] < lo[k] || o[k] > hi[k]) return std::nullopt;
      continue;
    }
    double t0 = (lo[k] - o[k]) / d[k], t1 = (hi[k] - o[k]) / d[k];
    if (t0 > t1) std::swap(t0, t1);
    s.enter = std::max(s.enter, t0);
    s.exit = std::min(s.exit, t1);
  }
  if (s.enter > s.exit) return std::nullopt;
  return s;
}

/// The ray parameter where the fluid meets the solid, for a shape whose volume the ray crosses
/// over `span`: an ordinary solid is entered at span.enter, a container's wall at span.exit.
std::optional<double> entryOfSpan(const Span& span, bool inside, double tMin, double tMax) {
  if (!inside && span.enter < tMin) return std::nullopt;  // the eye is in the solid: cut away
  const double t = inside ? span.exit : span.enter;
  if (t < tMin || t > tMax) return std::nullopt;
  return t;
}

/// A lower bound of the distance (m) from a local point to the surface, positive on the fluid's
/// side. The terrain's bilinear height is evaluated here rather than through HeightGrid::height:
/// the march calls it tens of times per pixel, and this form (same clamping at the grid's edges,
/// a multiplication for the division) is the renderer's inner loop.
class FluidGap {
 public:
  explicit FluidGap(const WorldSolid& s) : s_(s), sign_(s.body.inside ? -s.stepScale : s.stepScale) {
    if (const HeightGrid* g = s.body.shape == ColliderShape::Heightfield ? s.body.terrain.get() : nullptr)
      inverseCell_ = 1.0 / g->cell();
  }

  double operator()(const Vec3& local) const {
    const Collider<3>& c = s_.body;
    const double solid = c.shape == ColliderShape::Heightfield ? local[2] - height(*c.terrain, local[0], local[1])
                                                               : c.localSolidDistance(local);
    return sign_ * solid;
  }

 private:
  double height(const HeightGrid& g, double x, double y) const {
    const double u = std::clamp((x - g.x0()) * inverseCell_, 0.0, double(g.nx() - 1));
    const double v = std::clamp((y - g.y0()) * inverseCell_, 0.0, double(g.ny() - 1));
    const int i = std::min(int(u), g.nx() - 2), j = std::min(int(v), g.ny() - 2);
    const double fx = u - i, fy = v - j;
    return (g.node(i, j) * (1 - fx) + g.node(i + 1, j) * fx) * (1 - fy) +
           (g.node(i, j + 1) * (1 - fx) + g.node(i + 1, j + 1) * fx) * fy;
  }

  const WorldSolid& s_;
  double sign_;               ///< fluid side, times the step scale
  double inverseCell_ = 0.0;  ///< 1/m, terrain
};

/// Box (local coordinates) that holds the surface of a shape that is marched.
std::optional<Span> marchBounds(const Collider<3>& c, const Vec3& o, const Vec3& d) {
  const double margin = 1e-6;
  switch (c.shape) {
    case ColliderShape::Capsule: {
      Vec3 lo, hi;
      for (int k = 0; k < 3; ++k) {
        lo[k] = std::min(c.point[k], c.pointB[k]) - c.radius - margin;
        hi[k] = std::max(c.point[k], c.pointB[k]) + c.radius + margin;
      }
      return boxSpan(lo, hi, o, d);
    }
    case ColliderShape::Mesh: {
      const Vec3 m{{margin, margin, margin}};
      return boxSpan(c.mesh->origin() - m, c.mesh->upper() + m, o, d);
    }
    case ColliderShape::Heightfield:
      return boxSpan(Vec3{{-kUnbounded, -kUnbounded, c.terrain->minHeight() - margin}},
                     Vec3{{kUnbounded, kUnbounded, c.terrain->maxHeight() + margin}}, o, d);
    default: return std::nullopt;
  }
}

/// The crossing bracketed by a (fluid, gap ga > 0) and b (solid, gb <= 0): bisection down to a
/// small share of the footprint, then the secant through the bracket's ends.
double refineCrossing(const FluidGap& fluidGap, const Vec3& o, const Vec3& d, double a, double ga, double b, double gb,
                      double footprint) {
  for (int k = 0; k < kMaxBisections && b - a > kBracket * footprint; ++k) {
    const double m = 0.5 * (a + b), gm = fluidGap(o + m * d);
    if (gm > 0.0) a = m, ga = gm;
    else b = m, gb = gm;
  }
  return a + (b - a) * ga / (ga - gb);
}

/// Sphere tracing (Hart 1996) of the fluid-side gap, over-relaxed as in Keinert et al. 2014,
/// "Enhanced Sphere Tracing": steps of kOverRelax times the distance bound (at least the
/// footprint), kept only when the bound spheres at both ends still cover the step (else the plain
/// step), so no surface is skipped. First out of a solid the ray starts in, then up to the
/// surface; a step that lands in the solid is refined by bisection.
std::optional<double> march(const WorldSolid& s, const Vec3& o, const Vec3& d, double ta, double tb,
                            const Footprint& footprint) {
  const FluidGap fluidGap(s);
  constexpr double kOverRelax = 1.6;
  const double speed = norm(d);
  double t = ta, gap = fluidGap(o + t * d);
  bool fluid = gap > 0.0;
  for (int i = 0; i < kMaxMarchSteps && t < tb; ++i) {
    const double safe = std::abs(gap) / speed;
    double next = std::min(tb, t + std::max(kOverRelax * safe, footprint.at(t)));
    double nextGap = fluidGap(o + next * d);
    if ((std::abs(gap) + std::abs(nextGap)) / speed < next - t && next - t > footprint.at(t)) {
      next = std::min(tb, t + std::max(safe, footprint.at(t)));
      nextGap = fluidGap(o + next * d);
    }
    if (fluid && nextGap <= 0.0) return refineCrossing(fluidGap, o, d, t, gap, next, nextGap, footprint.at(t));
    fluid = fluid || nextGap > 0.0;
    t = next;
    gap = nextGap;
  }
  return std::nullopt;
}

std::optional<double> localEntry(const WorldSolid& s, const Vec3& o, const Vec3& d, double tMin, double tMax,
                                 const Footprint& footprint) {
  const Collider<3>& c = s.body;
  switch (c.shape) {
    case ColliderShape::Plane: {
      // Signed gap a + b t on the fluid's side: the fluid is left where it falls through zero.
      const double sign = c.inside ? -1.0 : 1.0;
      const double a = sign * dot(o - c.point, c.normal), b = sign * dot(d, c.normal);
      if (!(a > 0.0) || !(b < 0.0)) return std::nullopt;
      const double t = -a / b;
      if (t < tMin || t > tMax) return std::nullopt;
      return t;
    }
    case ColliderShape::Sphere: {
      const auto span = sphereSpan(c.point, c.radius, o, d);
      return span ? entryOfSpan(*span, c.inside, tMin, tMax) : std::nullopt;
    }
    case ColliderShape::Box: {
      const auto span = boxSpan(c.point - c.halfExtents, c.point + c.halfExtents, o, d);
      return span ? entryOfSpan(*span, c.inside, tMin, tMax) : std::nullopt;
    }
    default: {
      const auto span = marchBounds(c, o, d);
      if (!span) return std::nullopt;
      const double ta = std::max(tMin, span->enter), tb = std::min(tMax, span->exit);
      if (!(ta < tb)) return std::nullopt;
      return march(s, o, d, ta, tb, footprint);
    }
  }
}

}  // namespace

World::World(std::vector<Collider<3>> solids, std::vector<Collider<2>> outlines) : outlines_(std::move(outlines)) {
  for (Collider<3>& c : solids) {
    const double scale = stepScaleFor(c);
    solids_.push_back({std::move(c), scale});
  }
}

WorldFrame World::at(double time) const {
  WorldFrame f{solids_, outlines_, hasFloor(), still()};
  for (WorldSolid& s : f.solids) s.body.advance(time);  // from rest (clock 0) to `time`
  for (Collider<2>& c : f.outlines) c.advance(time);
  return f;
}

bool World::still() const {
  for (const WorldSolid& s : solids_)
    if (!s.body.motion.keys.empty() || squaredNorm(s.body.velocity) > 0.0) return false;
  for (const Collider<2>& c : outlines_)
    if (!c.motion.keys.empty() || squaredNorm(c.velocity) > 0.0) return false;
  return true;
}

bool World::hasFloor() const {
  for (const WorldSolid& s : solids_) {
    const Collider<3>& c = s.body;
    if (c.shape == ColliderShape::Heightfield || (c.shape == ColliderShape::Box && c.inside)) return true;
    if (c.shape == ColliderShape::Plane && !c.inside && c.normal[2] > 0.9999 * norm(c.normal)) return true;
  }
  return false;
}

std::optional<WorldHit> castRay(const WorldSolid& solid, const Vec3& origin, const Vec3& direction, double tMin,
                                double tMax, const Footprint& footprint) {
  const Collider<3>& c = solid.body;
  // The ray in the shape's rest frame: x_local = R^T (x - pivot - translation) + pivot is affine,
  // so the ray parameter is the same in both frames.
  const Vec3 o = c.motion.moved ? c.motion.localFromWorld(origin) : origin;
  const Vec3 d = c.motion.moved ? applyTransposed(c.motion.pose.rotation, direction) : direction;
  const auto t = localEntry(solid, o, d, tMin, tMax, footprint);
  if (!t) return std::nullopt;
  return WorldHit{*t, c.outwardNormal(origin + *t * direction)};
}

}  // namespace molten
