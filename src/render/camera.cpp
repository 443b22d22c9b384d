#include "render/camera.h"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace molten {
namespace {

constexpr double kNearDistance = 1e-6;  ///< m; spheres reaching closer to the eye are skipped
constexpr double kFrameMargin = 0.9;    ///< fraction of the field of view the framed box may fill
constexpr double kViewAzimuth = -60.0;  ///< degrees from +x: in front of the x-z plane, to the right
constexpr double kViewElevation = 28.0; ///< degrees above the horizon

Vec3 normalized(const Vec3& v) { return v / norm(v); }
double radians(double degrees) { return degrees * std::numbers::pi / 180.0; }

/// Projected coordinate x/z of a sphere's extreme point, conservative for the perspective divide.
double maxRatio(double lateral, double r, double z) { return (lateral + r) / (lateral + r > 0.0 ? z - r : z + r); }
double minRatio(double lateral, double r, double z) { return (lateral - r) / (lateral - r < 0.0 ? z - r : z + r); }

}  // namespace

Bounds unite(const Bounds& a, const Bounds& b) {
  Bounds u;
  for (int k = 0; k < 3; ++k) {
    u.min[k] = std::min(a.min[k], b.min[k]);
    u.max[k] = std::max(a.max[k], b.max[k]);
  }
  return u;
}

bool contains(const Bounds& outer, const Bounds& inner) {
  for (int k = 0; k < 3; ++k)
    if (inner.min[k] < outer.min[k] || inner.max[k] > outer.max[k]) return false;
  return true;
}

Bounds padded(const Bounds& b, double fraction, double minExtent) {
  const Vec3 e = b.extent();
  const double grow = fraction * std::max({e[0], e[1], e[2]});
  Bounds p = b;
  for (int k = 0; k < 3; ++k) {
    const double half = 0.5 * std::max(e[k] + 2.0 * grow, minExtent);
    const double c = 0.5 * (b.min[k] + b.max[k]);
    p.min[k] = c - half;
    p.max[k] = c + half;
  }
  return p;
}

Camera::Camera(const Vec3& eye, const Vec3& forward, const Vec3& up, int width, int height)
    : eye_(eye), forward_(normalized(forward)), width_(width), height_(height) {
  right_ = normalized(cross(forward_, up));
  up_ = cross(right_, forward_);
}

Camera Camera::perspective(const CameraSettings& s, int width, int height) {
  Camera c(s.position, s.lookAt - s.position, s.up, width, height);
  c.focal_ = 0.5 * height / std::tan(0.5 * radians(s.fovDegrees));
  return c;
}

Camera Camera::orthographic(const Vec3& center, double halfHeight, int width, int height) {
  Camera c(center, Vec3{{0.0, 0.0, -1.0}}, Vec3{{0.0, 1.0, 0.0}}, width, height);
  c.orthographic_ = true;
  c.metresPerPixel_ = halfHeight / (0.5 * height);
  return c;
}

Vec3 Camera::toCamera(const Vec3& world) const { return directionToCamera(world - eye_); }

Vec3 Camera::directionToCamera(const Vec3& w) const {
  return Vec3{{dot(w, right_), dot(w, up_), dot(w, forward_)}};
}

Vec3 Camera::directionToWorld(const Vec3& c) const { return c[0] * right_ + c[1] * up_ + c[2] * forward_; }

Vec3 Camera::pointToWorld(const Vec3& c) const { return eye_ + directionToWorld(c); }

PixelRect Camera::clip(double x0, double x1, double y0, double y1) const {
  // Pixel i is covered when its centre i + 0.5 lies in [x0, x1]; clamp before converting to int.
  const auto lo = [](double v, int n) { return int(std::clamp(std::ceil(v - 0.5), -1.0, double(n))); };
  const auto hi = [](double v, int n) { return int(std::clamp(std::floor(v - 0.5), -1.0, double(n))); };
  PixelRect r{std::max(lo(x0, width_), 0), std::min(hi(x1, width_), width_ - 1),
              std::max(lo(y0, height_), 0), std::min(hi(y1, height_), height_ - 1)};
  return r;
}

PixelRect Camera::sphereRect(const Vec3& c, double r) const {
  const double cx = 0.5 * width_, cy = 0.5 * height_;
  if (!isFinite(c)) return {};  // a diverged particle is not drawn (and never reaches an int cast)
  if (orthographic_) {
    if (c[2] + r <= 0.0) return {};
    const double s = 1.0 / metresPerPixel_;
    return clip(cx + (c[0] - r) * s, cx + (c[0] + r) * s, cy - (c[1] + r) * s, cy - (c[1] - r) * s);
  }
  if (c[2] - r <= kNearDistance) return {};
  return clip(cx + focal_ * minRatio(c[0], r, c[2]), cx + focal_ * maxRatio(c[0], r, c[2]),
              cy - focal_ * maxRatio(c[1], r, c[2]), cy - focal_ * minRatio(c[1], r, c[2]));
}

bool validCamera(const CameraSettings& s) {
  if (!(s.fovDegrees > 0.0 && s.fovDegrees < 180.0)) return false;
  const Vec3 view = s.lookAt - s.position;
  if (!(norm(view) > 0.0) || !(norm(s.up) > 0.0)) return false;
  return norm(cross(view / norm(view), s.up / norm(s.up))) > 1e-6;
}

CameraSettings frameBox(const Bounds& box, int width, int height, double fovDegrees) {
  const double az = radians(kViewAzimuth), el = radians(kViewElevation);
  const Vec3 toEye{{std::cos(el) * std::cos(az), std::cos(el) * std::sin(az), std::sin(el)}};
  const Vec3 forward = -toEye;
  const Vec3 worldUp{{0.0, 0.0, 1.0}};
  const Vec3 right = normalized(cross(forward, worldUp));
  const Vec3 up = cross(right, forward);
  const double tanV = kFrameMargin * std::tan(0.5 * radians(fovDegrees));
  const double tanH = tanV * double(width) / double(height);
  // Camera at target - dist * forward: corner (a, b, c) in the view basis sits at depth dist + c
  // and is inside the frame when |a| <= tanH (dist + c) and |b| <= tanV (dist + c).
  const Vec3 target = box.center();
  double dist = 0.0;
  for (int corner = 0; corner < 8; ++corner) {
    const Vec3 p{{(corner & 1) ? box.max[0] : box.min[0], (corner & 2) ? box.max[1] : box.min[1],
                  (corner & 4) ? box.max[2] : box.min[2]}};
    const Vec3 rel = p - target;
    const double a = dot(rel, right), b = dot(rel, up), c = dot(rel, forward);
    dist = std::max({dist, std::abs(a) / tanH - c, std::abs(b) / tanV - c, kNearDistance - c});
  }
  return {target + dist * toEye, target, worldUp, fovDegrees};
}

Camera frameBoxTopView(const Bounds& box, int width, int height) {
  const Vec3 e = box.extent();
  const double halfHeight = std::max(0.5 * e[1], 0.5 * e[0] * double(height) / double(width)) / kFrameMargin;
  const double lift = std::max({1.0, 10.0 * e[0], 10.0 * e[1]});  // above everything, any z works
  Vec3 eye = box.center();
  eye[2] = box.max[2] + lift;
  return Camera::orthographic(eye, halfHeight, width, height);
}

const Bounds& FramingTracker::update(const Bounds& frame) {
  // Headroom at a re-framing, per side: mostly in proportion to each axis' own extent, so a long
  // thin flow stays long and thin in the frame, plus a little for axes that have not moved yet.
  constexpr double kOwn = 0.2, kLargest = 0.03;
  seen_ = seen_ ? unite(*seen_, frame) : frame;
  if (!box_) box_ = frame;
  else if (!contains(*box_, frame)) {
    const Vec3 e = seen_->extent();
    const double largest = std::max({e[0], e[1], e[2]});
    Bounds grown = *seen_;
    for (int k = 0; k < 3; ++k) {
      grown.min[k] -= kOwn * e[k] + kLargest * largest;
      grown.max[k] += kOwn * e[k] + kLargest * largest;
    }
    box_ = grown;
  }
  return *box_;
}

}  // namespace molten
