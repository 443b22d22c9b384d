#pragma once
// The built-in preview renderer: particles as Lambert-shaded spheres (exact ray-sphere hits in a
// depth buffer), the scene's colliders (render/world.h) in the same depth buffer, a checkered
// ground plane at z = 0 where no collider is the floor, and a background gradient.
// Rows are split into bands rasterised independently through parallelFor; each band draws its
// particles in index order, so the image is the same at any thread count.
#include <array>
#include <cstdint>
#include <functional>
#include <memory>
#include <mutex>
#include <optional>
#include <span>
#include <vector>

#include "core/result.h"
#include "io/ply.h"
#include "render/camera.h"
#include "render/colormap.h"
#include "render/image.h"
#include "render/preview_settings.h"
#include "render/world.h"

namespace molten {

class BackdropCache;

/// What the renderer draws with, beyond the particles themselves.
struct RenderView {
  Camera camera;
  bool ground = false;           ///< the horizontal ground plane (3D)
  double groundHeight = 0.0;     ///< m, z of the ground plane
  double groundCell = 0.1;       ///< m, checker square size
  double fogDistance = 1e30;     ///< m; the ground fades into the background over this distance
  const WorldFrame* world = nullptr;  ///< colliders at the frame's time (not owned; null: none)
  BackdropCache* backdrop = nullptr;  ///< reuse of the picture behind the particles (not owned)
};

/// The picture behind the particles (sky, ground, colliders), linear, with its depths.
struct Backdrop {
  std::vector<Rgb> colour;
  std::vector<float> depth;
};

/// Frames with the same view and colliders that do not move share one backdrop: the first draws
/// it, the others copy it. A film's camera stands still for long stretches and terrain is the
/// costliest thing in it. Frames rendered in parallel may share the cache; use one per World.
class BackdropCache {
 public:
  /// The backdrop of `view`, drawn by `draw` unless the cache holds the same view's.
  std::shared_ptr<const Backdrop> get(const RenderView& view, const std::function<Backdrop()>& draw);

 private:
  std::mutex mutex_;
  std::optional<RenderView> view_;
  std::shared_ptr<const Backdrop> backdrop_;
};

/// Particles ready to draw: world positions (m) and linear colours.
struct SpriteBatch {
  std::span<const float> x, y, z;
  std::span<const Rgb> colour;
  double radius = 0.025;  ///< m
};

Image renderSprites(const SpriteBatch& batch, const RenderView& view);

/// A closed triangle surface ready to draw: world vertices (m), a linear colour per vertex, and
/// triangles wound counter-clockwise seen from outside (io/mesh_ply.h's SurfaceTriangles).
struct SurfaceBatch {
  std::span<const std::array<float, 3>> vertices;
  std::span<const std::array<std::uint32_t, 3>> triangles;
  std::span<const Rgb> colour;  ///< one per vertex
};

/// The surface z-buffered over the same backdrop as the sprites: faces turned away from the eye
/// are culled, faces reaching behind the eye are dropped, vertex colours are Lambert-shaded by
/// area-weighted vertex normals and interpolated across each face (Gouraud). Bands draw their
/// faces in index order, so the image is the same at any thread count.
Image renderSurface(const SurfaceBatch& batch, const RenderView& view);

/// What a frame alone does not say: the scene's dimension and spacing, and for films a fixed
/// framing box, the colliders at the frame's time and one colour range for every frame.
struct PreviewContext {
  int dimension = 3;
  double particleSpacing = 0.05;      ///< m
  std::optional<Bounds> framing;      ///< omitted: the frame's own bounding box
  const WorldFrame* world = nullptr;  ///< not owned; null: particles only
  std::optional<ValueRange> range;    ///< the film's colour range (settings.range wins); omitted: see colourRange
  double solidus = 0.0;               ///< K, the material's: the temperature map's glow fades below it
  BackdropCache* backdrop = nullptr;  ///< not owned; null: every frame draws its own backdrop
};

/// Bounding box of the frame's x, y, z columns (a unit box at the origin when empty).
Result<Bounds> frameBounds(const ParticleFrame& frame);
/// The attribute per particle ("speed" from vx, vy, vz); an error names the missing column.
Result<std::vector<float>> attributeValues(const ParticleFrame& frame, ColorAttribute attribute);
/// The range a frame's colours use: the settings' range, else the film's, else (a frame alone)
/// kIncandescenceSpan for temperature and the frame's own min..max otherwise.
ValueRange colourRange(const PreviewSettings& settings, const std::optional<ValueRange>& film,
                       std::span<const float> values);
/// The camera and what surrounds the particles; the checker ground only where no collider is the floor.
RenderView makeView(const PreviewSettings& settings, const Bounds& framing, int dimension, double radius,
                    const WorldFrame* world = nullptr);

/// One frame, start to finish: attribute, colours, camera, pixels.
Result<Image> renderPreview(const ParticleFrame& frame, const PreviewSettings& settings,
                            const PreviewContext& context);

}  // namespace molten
