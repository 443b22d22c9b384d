#pragma once
// Cameras of the preview renderer. Camera space: x right, y up, z forward (into the picture);
// pixel (0, 0) is the top-left corner. Perspective cameras come from settings or are framed on a
// bounding box from a 3/4 elevated view; 2D scenes get an orthographic view of the x-y plane.
#include <array>
#include <optional>

#include "core/vec.h"

namespace molten {

struct Bounds {
  Vec3 min{}, max{};  ///< m
  Vec3 center() const { return 0.5 * (min + max); }
  Vec3 extent() const { return max - min; }
};

Bounds unite(const Bounds& a, const Bounds& b);
bool contains(const Bounds& outer, const Bounds& inner);
/// Grows each side by `fraction` of the largest extent, and to at least `minExtent` overall.
Bounds padded(const Bounds& b, double fraction, double minExtent);

struct CameraSettings {
  Vec3 position{{3.0, -4.0, 2.5}};  ///< m
  Vec3 lookAt{};                    ///< m
  Vec3 up{{0.0, 0.0, 1.0}};         ///< world direction shown upwards (z-up scenes)
  double fovDegrees = 40.0;         ///< vertical field of view, degrees, (0, 180)
};

/// A ray in camera space. `direction` has z = 1, so a ray parameter is the depth along the view
/// axis: one depth buffer serves spheres and ground, and no pixel needs a normalisation.
struct Ray {
  Vec3 origin, direction;
};

/// Pixel rectangle [x0, x1] x [y0, y1] (inclusive, clipped to the image; empty when x0 > x1).
struct PixelRect {
  int x0 = 0, x1 = -1, y0 = 0, y1 = -1;
  bool empty() const { return x0 > x1 || y0 > y1; }
};

class Camera {
 public:
  static Camera perspective(const CameraSettings& settings, int width, int height);
  /// Looks down -z at the x-y plane, `halfHeight` metres from the centre to the top edge.
  static Camera orthographic(const Vec3& center, double halfHeight, int width, int height);

  Vec3 toCamera(const Vec3& world) const;
  Vec3 directionToCamera(const Vec3& world) const;
  Vec3 directionToWorld(const Vec3& camera) const;
  Vec3 pointToWorld(const Vec3& camera) const;
  Ray pixelRay(double px, double py) const {
    const double dx = px - 0.5 * width_, dy = 0.5 * height_ - py;
    if (orthographic_) return {Vec3{{dx * metresPerPixel_, dy * metresPerPixel_, 0.0}}, Vec3{{0.0, 0.0, 1.0}}};
    return {Vec3{}, Vec3{{dx / focal_, dy / focal_, 1.0}}};
  }
  /// Pixel coordinates (x right, y down, continuous) of a camera-space point in front of the
  /// eye: the inverse of pixelRay.
  std::array<double, 2> toPixel(const Vec3& c) const {
    if (orthographic_) return {0.5 * width_ + c[0] / metresPerPixel_, 0.5 * height_ - c[1] / metresPerPixel_};
    return {0.5 * width_ + focal_ * c[0] / c[2], 0.5 * height_ - focal_ * c[1] / c[2]};
  }
  /// Pixels a sphere (centre in camera space) may cover; empty if behind or off-screen.
  PixelRect sphereRect(const Vec3& center, double radius) const;

  int width() const { return width_; }
  int height() const { return height_; }
  bool orthographicView() const { return orthographic_; }
  /// Metres one pixel spans across the view at depth `depth` (camera z).
  double pixelSize(double depth) const { return orthographic_ ? metresPerPixel_ : depth / focal_; }
  const Vec3& eye() const { return eye_; }
  friend bool operator==(const Camera&, const Camera&) = default;

 private:
  Camera(const Vec3& eye, const Vec3& forward, const Vec3& up, int width, int height);
  PixelRect clip(double x0, double x1, double y0, double y1) const;

  Vec3 eye_, right_, up_, forward_;
  int width_ = 0, height_ = 0;
  bool orthographic_ = false;
  double focal_ = 1.0;           ///< perspective: pixels per unit of x/z
  double metresPerPixel_ = 1.0;  ///< orthographic
};

/// True if the settings describe a usable camera (distinct position and target, up not along the
/// view direction, fov in (0, 180)).
bool validCamera(const CameraSettings& settings);

/// A 3/4 elevated view that fits the box's corners with a margin.
CameraSettings frameBox(const Bounds& box, int width, int height, double fovDegrees = 40.0);
/// The orthographic top view of the x-y plane fitting the box with a margin (2D scenes).
Camera frameBoxTopView(const Bounds& box, int width, int height);

/// Keeps a film's camera still: the framing box only changes when particles leave it, and then
/// becomes everything seen so far plus headroom, so a spreading flow re-frames a few times rather
/// than every frame (and headroom does not pile up over re-framings).
class FramingTracker {
 public:
  explicit FramingTracker(std::optional<Bounds> initial = std::nullopt) : seen_(initial), box_(initial) {}
  /// Continues a tracker from its state (a resumed run's film frames as the interrupted one did).
  FramingTracker(std::optional<Bounds> seen, std::optional<Bounds> box) : seen_(seen), box_(box) {}
  const Bounds& update(const Bounds& frame);
  const std::optional<Bounds>& seen() const { return seen_; }
  const std::optional<Bounds>& box() const { return box_; }

 private:
  std::optional<Bounds> seen_, box_;
};

}  // namespace molten
