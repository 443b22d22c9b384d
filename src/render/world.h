#pragma once
// The scene's colliders in the preview. 3D: every collider is ray-cast into the depth buffer the
// particles use (exact hits for planes, spheres and boxes; sphere tracing of the signed distance
// for capsules and meshes; a marched height test for terrain), Lambert-shaded in a neutral rock
// colour. 2D: solids are filled dimly and outlined. Colliders are posed at the frame's time, so
// keyframed bodies move in the film as they did in the run.
//
// What is drawn is the surface the fluid touches: a ray draws the first point where it passes
// from the fluid's side into the solid. A tank (inside box) therefore shows its floor and far
// walls and not the near ones, and a solid around the eye is cut away.
#include <optional>
#include <vector>

#include "core/collider.h"
#include "render/colormap.h"

namespace molten {

inline constexpr Rgb kRockAlbedo{0.20f, 0.19f, 0.18f};  ///< linear; neutral grey-brown basalt, lit

/// A solid as the ray caster sees it: the collider, and the factor that turns its distance
/// estimate into a step that cannot pass through the surface.
struct WorldSolid {
  Collider<3> body;
  double stepScale = 1.0;  ///< (0, 1]: 1 for exact distances; terrain: 1 / sqrt(1 + max slope^2)
};

/// The colliders of one frame, posed at its time.
struct WorldFrame {
  std::vector<WorldSolid> solids;     ///< 3D scenes
  std::vector<Collider<2>> outlines;  ///< 2D scenes
  bool floor = false;                 ///< World::hasFloor()
  bool still = true;                  ///< no collider moves: every frame's poses are these
};

/// The scene's colliders at t = 0, built once per film; at(t) poses them for a frame.
class World {
 public:
  World() = default;
  World(std::vector<Collider<3>> solids, std::vector<Collider<2>> outlines);

  /// Each collider moved to its pose at `time` (s): keyframes, else its constant velocity.
  WorldFrame at(double time) const;
  /// True when a collider is the floor (an upward plane, a terrain or a tank), which then
  /// replaces the checker ground.
  bool hasFloor() const;
  /// True when no collider has keyframes or a velocity.
  bool still() const;
  bool empty() const { return solids_.empty() && outlines_.empty(); }

 private:
  std::vector<WorldSolid> solids_;
  std::vector<Collider<2>> outlines_;
};

struct WorldHit {
  double t = 0.0;  ///< ray parameter of the hit
  Vec3 normal{};   ///< world, unit, on the fluid's side
};

/// The smallest marching step in ray parameter t, about half a pixel's footprint at t: steps
/// finer than a pixel cannot change the picture, and a grazing ray would otherwise never end.
struct Footprint {
  double base = 0.0;  ///< orthographic: constant
  double perT = 0.0;  ///< perspective: grows with the depth
  double at(double t) const { return base + perT * t; }
};

/// First entry of the ray origin + t direction (world; t in [tMin, tMax]) from the fluid's side
/// into the solid.
std::optional<WorldHit> castRay(const WorldSolid& solid, const Vec3& origin, const Vec3& direction, double tMin,
                                double tMax, const Footprint& footprint);

}  // namespace molten
