#include "render/preview.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

#include <fmt/format.h>

#include "core/parallel.h"

namespace molten {
namespace {

constexpr int kBandRows = 8;             ///< rows per independently rasterised band
constexpr float kAmbient = 0.22f;        ///< fraction of the albedo lit without the key light
constexpr Rgb kSkyTop{0.010f, 0.012f, 0.020f};     ///< linear background at the top edge
constexpr Rgb kSkyBottom{0.060f, 0.066f, 0.082f};  ///< ... and at the bottom edge
constexpr float kGroundLight = 0.085f, kGroundDark = 0.068f;  ///< checker albedos (subtle)
constexpr float kRockChecker = 0.9f;     ///< the colliders' darker checker cells, relative

/// The key light sits above and left of the camera (camera space: x right, y up, z forward), so
/// any view, framed or given, shows lit tops and a readable terminator.
Vec3 keyLight() {
  const Vec3 l{{-0.45, 0.70, -0.55}};
  return l / norm(l);
}

Rgb scale(const Rgb& c, float s) { return {c.r * s, c.g * s, c.b * s}; }
Rgb mix(const Rgb& a, const Rgb& b, float s) {
  return {a.r + (b.r - a.r) * s, a.g + (b.g - a.g) * s, a.b + (b.b - a.b) * s};
}
float lambert(const Vec3& normal, const Vec3& light) {
  return kAmbient + (1.0f - kAmbient) * float(std::max(0.0, dot(normal, light)));
}

struct Sprite {
  Vec3 center;  ///< camera space
  Rgb colour;
  PixelRect rect;
};

/// Linear colour and depth (along the view axis) per pixel; bands write disjoint rows.
struct Target {
  int width, height;
  std::vector<Rgb> colour;
  std::vector<float> depth;
  std::size_t at(int x, int y) const { return std::size_t(y) * std::size_t(width) + std::size_t(x); }
};

Rgb background(const Target& t, int y) { return mix(kSkyTop, kSkyBottom, (y + 0.5f) / float(t.height)); }

void drawBackgroundRow(Target& t, const RenderView& view, int y) {
  const Rgb sky = background(t, y);
  const Camera& cam = view.camera;
  const Vec3 groundNormal = cam.directionToCamera(Vec3{{0.0, 0.0, 1.0}});
  const float groundLit = lambert(groundNormal, keyLight());
  const bool ground = view.ground && cam.eye()[2] > view.groundHeight;
  for (int x = 0; x < t.width; ++x) {
    const std::size_t k = t.at(x, y);
    t.colour[k] = sky;
    t.depth[k] = std::numeric_limits<float>::infinity();
    if (!ground) continue;
    const Ray ray = cam.pixelRay(x + 0.5, y + 0.5);
    const Vec3 o = cam.pointToWorld(ray.origin), d = cam.directionToWorld(ray.direction);
    if (d[2] >= 0.0) continue;
    const double depth = (view.groundHeight - o[2]) / d[2];
    const Vec3 hit = o + depth * d;
    const bool odd = (long(std::floor(hit[0] / view.groundCell)) + long(std::floor(hit[1] / view.groundCell))) & 1;
    const Rgb lit = scale(Rgb{1.0f, 1.0f, 1.0f}, (odd ? kGroundDark : kGroundLight) * groundLit);
    // Exponential fog hides the checker's aliasing towards the horizon.
    t.colour[k] = mix(sky, lit, float(std::exp(-depth * norm(d) / view.fogDistance)));
    t.depth[k] = float(depth);
  }
}

/// The colliders behind and under the particles: the nearest hit along each pixel's ray, shaded
/// like the ground (Lambert, key light, fog) in the rock colour.
void drawSolidsRow(Target& t, const RenderView& view, int y) {
  const Camera& cam = view.camera;
  const Vec3 light = keyLight();
  const double farT = 3.0 * view.fogDistance;  // fogged to under 5 % of the rock's colour beyond
  const Footprint footprint = cam.orthographicView() ? Footprint{0.5 * cam.pixelSize(1.0), 0.0}
                                                     : Footprint{0.0, 0.5 * cam.pixelSize(1.0)};
  const Rgb sky = background(t, y);
  for (int x = 0; x < t.width; ++x) {
    const Ray ray = cam.pixelRay(x + 0.5, y + 0.5);
    const Vec3 o = cam.pointToWorld(ray.origin), d = cam.directionToWorld(ray.direction);
    const std::size_t k = t.at(x, y);
    std::optional<WorldHit> nearest;
    for (const WorldSolid& s : view.world->solids) {
      const double limit = std::min(farT, nearest ? nearest->t : double(t.depth[k]));
      if (auto hit = castRay(s, o, d, 1e-6, limit, footprint)) nearest = hit;
    }
    if (!nearest) continue;
    Vec3 n = cam.directionToCamera(nearest->normal);
    if (n[2] > 0.0) n = -n;  // the side the eye sees
    // A faint solid checker (world-aligned cubes of the ground's cell) gives flat faces a scale.
    const Vec3 p = o + nearest->t * d;
    const long cells = long(std::floor(p[0] / view.groundCell)) + long(std::floor(p[1] / view.groundCell)) +
                       long(std::floor(p[2] / view.groundCell));
    const Rgb lit = scale(kRockAlbedo, (cells & 1 ? kRockChecker : 1.0f) * lambert(n, light));
    t.colour[k] = mix(sky, lit, float(std::exp(-nearest->t * norm(d) / view.fogDistance)));
    t.depth[k] = float(nearest->t);
  }
}

/// 2D: solids dimly filled, their boundaries drawn as lines a pixel and a half wide. The plane
/// lies behind every particle (depth stays at infinity).
void drawOutlinesRow(Target& t, const RenderView& view, int y) {
  constexpr float kFill = 0.45f;  ///< solid interior, relative to the line's brightness
  const Camera& cam = view.camera;
  const double halfLine = 0.75 * cam.pixelSize(1.0);
  for (int x = 0; x < t.width; ++x) {
    const Vec3 p = cam.pointToWorld(cam.pixelRay(x + 0.5, y + 0.5).origin);
    const Vec2 q{{p[0], p[1]}};
    bool solid = false, line = false;
    for (const Collider<2>& c : view.world->outlines) {
      const double g = c.distance(q);
      solid = solid || g < 0.0;
      line = line || std::abs(g) < halfLine;
    }
    if (line) t.colour[t.at(x, y)] = kRockAlbedo;
    else if (solid) t.colour[t.at(x, y)] = scale(kRockAlbedo, kFill);
  }
}

void drawWorldRow(Target& t, const RenderView& view, int y) {
  if (!view.world) return;
  if (!view.world->solids.empty()) drawSolidsRow(t, view, y);
  if (!view.world->outlines.empty()) drawOutlinesRow(t, view, y);
}

/// Exact ray-sphere hits for the sprite's pixels in rows [y0, y1]; nearer hits win.
void drawSprite(Target& t, const Camera& cam, const Sprite& s, double radius, int y0, int y1) {
  const Vec3 light = keyLight();
  const double r2 = radius * radius;
  for (int y = std::max(y0, s.rect.y0); y <= std::min(y1, s.rect.y1); ++y)
    for (int x = s.rect.x0; x <= s.rect.x1; ++x) {
      // |o + t d - c|^2 = r^2 with d = (u, v, 1): a t^2 - 2 b t + (|c - o|^2 - r^2) = 0.
      const Ray ray = cam.pixelRay(x + 0.5, y + 0.5);
      const Vec3 oc = s.center - ray.origin;
      const double a = dot(ray.direction, ray.direction), b = dot(oc, ray.direction);
      const double disc = b * b - a * (dot(oc, oc) - r2);
      if (disc < 0.0) continue;
      const double depth = (b - std::sqrt(disc)) / a;
      const std::size_t k = t.at(x, y);
      if (depth <= 0.0 || depth >= t.depth[k]) continue;
      const Vec3 normal = (ray.origin + depth * ray.direction - s.center) / radius;
      t.depth[k] = float(depth);
      t.colour[k] = scale(s.colour, lambert(normal, light));
    }
}

/// Counting sort of item indices into row bands by their pixel rectangles, in index order within
/// each band: what keeps the picture independent of the thread count.
template <class RectOf>
void binByBand(std::size_t count, RectOf rectOf, int bands, std::vector<std::uint32_t>& start,
               std::vector<std::uint32_t>& items) {
  start.assign(std::size_t(bands) + 1, 0);
  for (std::size_t i = 0; i < count; ++i)
    if (const PixelRect r = rectOf(i); !r.empty())
      for (int b = r.y0 / kBandRows; b <= r.y1 / kBandRows; ++b) ++start[std::size_t(b) + 1];
  for (int b = 0; b < bands; ++b) start[std::size_t(b) + 1] += start[std::size_t(b)];
  items.resize(start.back());
  std::vector<std::uint32_t> fill(start.begin(), start.end() - 1);
  for (std::size_t i = 0; i < count; ++i)
    if (const PixelRect r = rectOf(i); !r.empty())
      for (int b = r.y0 / kBandRows; b <= r.y1 / kBandRows; ++b) items[fill[std::size_t(b)]++] = std::uint32_t(i);
}

/// A triangle in pixel space: corners (x right, y down), their depths (camera z) and shaded colours.
struct ScreenTriangle {
  std::array<std::array<double, 2>, 3> p;
  std::array<double, 3> depth;
  std::array<Rgb, 3> colour;
  PixelRect rect;
};

/// Pixel centres inside the triangle in rows [y0, y1], nearer hits win. Depth is interpolated as
/// 1/z under perspective (linear in the image) and as z under orthographic projection; colours
/// are interpolated in the image, which faces a pixel or two across cannot tell apart.
void drawTriangle(Target& t, const ScreenTriangle& tri, bool perspective, int y0, int y1) {
  const auto& [a, b, c] = tri.p;
  const double area = (b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0]);
  if (area == 0.0) return;
  const double inv = 1.0 / area;
  std::array<double, 3> q;
  for (int k = 0; k < 3; ++k) q[std::size_t(k)] = perspective ? 1.0 / tri.depth[std::size_t(k)] : tri.depth[std::size_t(k)];
  for (int y = std::max(y0, tri.rect.y0); y <= std::min(y1, tri.rect.y1); ++y)
    for (int x = tri.rect.x0; x <= tri.rect.x1; ++x) {
      const double px = x + 0.5, py = y + 0.5;
      // Barycentric weights from the edge functions, each the sub-triangle's share of the area.
      const double w0 = ((b[0] - px) * (c[1] - py) - (b[1] - py) * (c[0] - px)) * inv;
      const double w1 = ((c[0] - px) * (a[1] - py) - (c[1] - py) * (a[0] - px)) * inv;
      const double w2 = 1.0 - w0 - w1;
      if (w0 < 0.0 || w1 < 0.0 || w2 < 0.0) continue;
      const double qz = w0 * q[0] + w1 * q[1] + w2 * q[2];
      const double depth = perspective ? 1.0 / qz : qz;
      const std::size_t k = t.at(x, y);
      if (!(depth > 0.0) || depth >= t.depth[k]) continue;
      t.depth[k] = float(depth);
      const auto& col = tri.colour;
      t.colour[k] = {float(w0 * col[0].r + w1 * col[1].r + w2 * col[2].r),
                     float(w0 * col[0].g + w1 * col[1].g + w2 * col[2].g),
                     float(w0 * col[0].b + w1 * col[1].b + w2 * col[2].b)};
    }
}

Image toSrgb8(const Target& t) {
  std::array<std::uint8_t, 4096> lut{};
  for (std::size_t k = 0; k < lut.size(); ++k)
    lut[k] = std::uint8_t(std::lround(255.0 * srgbFromLinear(double(k) / double(lut.size() - 1))));
  const auto encode = [&lut](float v) {
    return lut[std::size_t(std::clamp(v, 0.0f, 1.0f) * float(lut.size() - 1) + 0.5f)];
  };
  Image img{t.width, t.height, std::vector<std::uint8_t>(3 * t.colour.size())};
  parallelFor(0, t.colour.size(), [&](std::size_t k) {
    img.rgb[3 * k] = encode(t.colour[k].r);
    img.rgb[3 * k + 1] = encode(t.colour[k].g);
    img.rgb[3 * k + 2] = encode(t.colour[k].b);
  }, 4096);
  return img;
}

/// A round step (1, 2 or 5 times a power of ten) near x, for the checker size.
double niceStep(double x) {
  const double p = std::pow(10.0, std::floor(std::log10(x)));
  const double m = x / p;
  return p * (m < 1.5 ? 1.0 : m < 3.5 ? 2.0 : m < 7.5 ? 5.0 : 10.0);
}

}  // namespace

std::shared_ptr<const Backdrop> BackdropCache::get(const RenderView& view, const std::function<Backdrop()>& draw) {
  const auto same = [](const RenderView& a, const RenderView& b) {
    return a.camera == b.camera && a.ground == b.ground && a.groundHeight == b.groundHeight &&
           a.groundCell == b.groundCell && a.fogDistance == b.fogDistance;
  };
  const std::lock_guard<std::mutex> lock(mutex_);  // frames in parallel wait for the one drawing
  if (!view_ || !same(*view_, view)) {
    backdrop_ = std::make_shared<const Backdrop>(draw());
    view_ = view;
    view_->world = nullptr;
    view_->backdrop = nullptr;
  }
  return backdrop_;
}

namespace {

Target emptyTarget(const Camera& cam) {
  const std::size_t n = std::size_t(cam.width()) * std::size_t(cam.height());
  return {cam.width(), cam.height(), std::vector<Rgb>(n), std::vector<float>(n)};
}

void drawBackdropRows(Target& t, const RenderView& view, int y0, int y1) {
  for (int y = y0; y <= y1; ++y) {
    drawBackgroundRow(t, view, y);
    drawWorldRow(t, view, y);
  }
}

Backdrop drawBackdrop(const RenderView& view) {
  Target t = emptyTarget(view.camera);
  const int bands = (t.height + kBandRows - 1) / kBandRows;
  parallelFor(0, std::size_t(bands), [&](std::size_t b) {
    drawBackdropRows(t, view, int(b) * kBandRows, std::min(int(b + 1) * kBandRows, t.height) - 1);
  }, 1);
  return {std::move(t.colour), std::move(t.depth)};
}

/// The frame's target over its backdrop (shared through view.backdrop when nothing moves), then
/// drawBand(target, band, y0, y1) for every band of rows, bands in parallel.
template <class DrawBand>
Image renderBands(const RenderView& view, DrawBand&& drawBand) {
  Target t = emptyTarget(view.camera);
  // Colliders that move change the backdrop every frame; still ones only with the view.
  std::shared_ptr<const Backdrop> backdrop;
  if (view.backdrop && (!view.world || view.world->still))
    backdrop = view.backdrop->get(view, [&view] { return drawBackdrop(view); });
  const int bands = (t.height + kBandRows - 1) / kBandRows;
  parallelFor(0, std::size_t(bands), [&](std::size_t b) {
    const int y0 = int(b) * kBandRows, y1 = std::min(y0 + kBandRows, t.height) - 1;
    if (backdrop) {
      const std::size_t a = t.at(0, y0), e = t.at(0, y1) + std::size_t(t.width);
      std::copy(backdrop->colour.begin() + long(a), backdrop->colour.begin() + long(e), t.colour.begin() + long(a));
      std::copy(backdrop->depth.begin() + long(a), backdrop->depth.begin() + long(e), t.depth.begin() + long(a));
    } else {
      drawBackdropRows(t, view, y0, y1);
    }
    drawBand(t, b, y0, y1);
  }, 1);
  return toSrgb8(t);
}

int bandCount(const Camera& cam) { return (cam.height() + kBandRows - 1) / kBandRows; }

/// Area-weighted vertex normals (unit, world; zero for an unused vertex), summed in face order.
std::vector<Vec3> vertexNormals(const SurfaceBatch& batch) {
  const auto at = [&](std::uint32_t i) {
    const auto& v = batch.vertices[i];
    return Vec3{{v[0], v[1], v[2]}};
  };
  std::vector<Vec3> n(batch.vertices.size(), Vec3{});
  for (const auto& f : batch.triangles) {
    const Vec3 a = at(f[0]), face = cross(at(f[1]) - a, at(f[2]) - a);  // |face| = twice the area
    for (std::uint32_t i : f) n[i] = n[i] + face;
  }
  for (Vec3& v : n)
    if (const double l = norm(v); l > 0.0) v = v / l;
  return n;
}

/// Faces the eye sees, in pixel space; culled faces get an empty rectangle.
std::vector<ScreenTriangle> projectSurface(const SurfaceBatch& batch, const Camera& cam) {
  constexpr double kNear = 1e-6;  ///< m; a face reaching this close to the eye's plane is dropped
  const std::vector<Vec3> normals = vertexNormals(batch);
  std::vector<Vec3> c(batch.vertices.size());
  std::vector<Rgb> shaded(batch.vertices.size());
  const Vec3 light = keyLight();
  parallelFor(0, c.size(), [&](std::size_t i) {
    const auto& v = batch.vertices[i];
    c[i] = cam.toCamera(Vec3{{v[0], v[1], v[2]}});
    shaded[i] = scale(batch.colour[i], lambert(cam.directionToCamera(normals[i]), light));
  }, 4096);
  const auto world = [&](std::uint32_t i) {
    const auto& v = batch.vertices[i];
    return Vec3{{v[0], v[1], v[2]}};
  };
  std::vector<ScreenTriangle> tris(batch.triangles.size());
  const bool ortho = cam.orthographicView();
  parallelFor(0, tris.size(), [&](std::size_t f) {
    const auto& idx = batch.triangles[f];
    const Vec3 &a = c[idx[0]], &b = c[idx[1]], &d = c[idx[2]];
    ScreenTriangle& t = tris[f];
    if (!ortho && std::min({a[2], b[2], d[2]}) <= kNear) return;
    // Seen from its back (outward normal away from the eye): hidden behind the front faces. The
    // normal is taken in the world: camera space (x right, y up, z forward) is left-handed.
    const Vec3 n = cam.directionToCamera(cross(world(idx[1]) - world(idx[0]), world(idx[2]) - world(idx[0])));
    if ((ortho ? n[2] : dot(n, a)) >= 0.0) return;
    double x0 = 1e300, x1 = -1e300, y0 = 1e300, y1 = -1e300;
    for (int k = 0; k < 3; ++k) {
      const Vec3& v = c[idx[std::size_t(k)]];
      t.p[std::size_t(k)] = cam.toPixel(v);
      t.depth[std::size_t(k)] = v[2];
      t.colour[std::size_t(k)] = shaded[idx[std::size_t(k)]];
      x0 = std::min(x0, t.p[std::size_t(k)][0]), x1 = std::max(x1, t.p[std::size_t(k)][0]);
      y0 = std::min(y0, t.p[std::size_t(k)][1]), y1 = std::max(y1, t.p[std::size_t(k)][1]);
    }
    // Pixel centres x + 0.5 in [x0, x1]; clipped to the image.
    if (x1 < 0.0 || y1 < 0.0 || x0 > cam.width() || y0 > cam.height()) return;
    t.rect = {std::max(0, int(std::ceil(x0 - 0.5))), std::min(cam.width() - 1, int(std::floor(x1 - 0.5))),
              std::max(0, int(std::ceil(y0 - 0.5))), std::min(cam.height() - 1, int(std::floor(y1 - 0.5)))};
  }, 4096);
  return tris;
}

}  // namespace

Image renderSprites(const SpriteBatch& batch, const RenderView& view) {
  const Camera& cam = view.camera;
  std::vector<Sprite> sprites(batch.x.size());
  parallelFor(0, sprites.size(), [&](std::size_t i) {
    const Vec3 c = cam.toCamera(Vec3{{batch.x[i], batch.y[i], batch.z[i]}});
    sprites[i] = {c, batch.colour[i], cam.sphereRect(c, batch.radius)};
  }, 1024);
  std::vector<std::uint32_t> start, items;
  binByBand(sprites.size(), [&](std::size_t i) { return sprites[i].rect; }, bandCount(cam), start, items);
  return renderBands(view, [&](Target& t, std::size_t b, int y0, int y1) {
    for (std::uint32_t k = start[b]; k < start[b + 1]; ++k) drawSprite(t, cam, sprites[items[k]], batch.radius, y0, y1);
  });
}

Image renderSurface(const SurfaceBatch& batch, const RenderView& view) {
  const Camera& cam = view.camera;
  const std::vector<ScreenTriangle> tris = projectSurface(batch, cam);
  std::vector<std::uint32_t> start, items;
  binByBand(tris.size(), [&](std::size_t i) { return tris[i].rect; }, bandCount(cam), start, items);
  const bool perspective = !cam.orthographicView();
  return renderBands(view, [&](Target& t, std::size_t b, int y0, int y1) {
    for (std::uint32_t k = start[b]; k < start[b + 1]; ++k) drawTriangle(t, tris[items[k]], perspective, y0, y1);
  });
}

Result<Bounds> frameBounds(const ParticleFrame& frame) {
  if (frame.count == 0) return Bounds{Vec3{{-0.5, -0.5, 0.0}}, Vec3{{0.5, 0.5, 1.0}}};
  const PlyColumn* cols[3] = {frame.column("x"), frame.column("y"), frame.column("z")};
  if (!cols[0] || !cols[1]) return Error{"the frame has no x and y columns"};
  Bounds b;
  for (int k = 0; k < 3; ++k) {
    if (!cols[k]) continue;  // 2D caches may omit z: it is 0
    const ValueRange r = valueRange(cols[k]->values);
    b.min[k] = r.min;
    b.max[k] = r.max;
  }
  return b;
}

Result<std::vector<float>> attributeValues(const ParticleFrame& frame, ColorAttribute attribute) {
  const auto missing = [&](const std::string& name) {
    std::string names;
    for (const PlyColumn& c : frame.columns) names += " " + c.name;
    return Error{fmt::format("the frame has no \"{}\" column (columns:{})", name, names)};
  };
  if (attribute != ColorAttribute::Speed) {
    const std::string name(colorAttributeName(attribute));
    const PlyColumn* c = frame.column(name);
    if (!c || c->integer) return missing(name);
    return c->values;
  }
  const PlyColumn *vx = frame.column("vx"), *vy = frame.column("vy"), *vz = frame.column("vz");
  if (!vx || !vy) return missing(vx ? "vy" : "vx");
  std::vector<float> speed(frame.count);
  for (std::size_t i = 0; i < frame.count; ++i) {
    const float z = vz ? vz->values[i] : 0.0f;
    speed[i] = std::sqrt(vx->values[i] * vx->values[i] + vy->values[i] * vy->values[i] + z * z);
  }
  return speed;
}

ValueRange colourRange(const PreviewSettings& settings, const std::optional<ValueRange>& film,
                       std::span<const float> values) {
  if (settings.range) return *settings.range;
  if (film) return *film;
  if (settings.attribute == ColorAttribute::Temperature) return kIncandescenceSpan;
  return valueRange(values);
}

RenderView makeView(const PreviewSettings& settings, const Bounds& framing, int dimension, double radius,
                    const WorldFrame* world) {
  // Spheres reach `radius` past their centres; a lone particle still gets a few diameters of view.
  const Vec3 r{{radius, radius, radius}};
  const Bounds box = padded(Bounds{framing.min - r, framing.max + r}, 0.0, 4.0 * radius);
  if (dimension == 2) return {frameBoxTopView(box, settings.width, settings.height), false, 0.0, 0.1, 1e30, world};
  const CameraSettings cs = settings.camera.value_or(frameBox(box, settings.width, settings.height));
  const Vec3 e = box.extent();
  const double size = std::max({e[0], e[1], e[2]});
  const double reach = norm(cs.position - box.center()) + size;
  // A collider that is the floor (plane, terrain, tank) is drawn itself; elsewhere the checker
  // ground stands at z = 0, lowered so that it never cuts through the material.
  const bool ground = settings.ground && !(world && world->floor);
  return {Camera::perspective(cs, settings.width, settings.height), ground, std::min(0.0, box.min[2]),
          niceStep(size / 8.0), 3.0 * reach, world};
}

Result<Image> renderPreview(const ParticleFrame& frame, const PreviewSettings& settings, const PreviewContext& context) {
  auto values = attributeValues(frame, settings.attribute);
  if (!values) return values.error();
  Bounds framing;
  if (context.framing) framing = *context.framing;
  else if (auto b = frameBounds(frame)) framing = b.value();
  else return b.error();
  const double radius = settings.radius > 0.0 ? settings.radius : 0.5 * context.particleSpacing;
  const ColorMap map(settings.attribute, colourRange(settings, context.range, values.value()), context.solidus);
  std::vector<Rgb> colours(frame.count);
  parallelFor(0, frame.count, [&](std::size_t i) { colours[i] = map(values.value()[i]); }, 4096);
  const PlyColumn *x = frame.column("x"), *y = frame.column("y"), *z = frame.column("z");
  if (!x || !y) return Error{"the frame has no x and y columns"};
  const std::vector<float> zeros(z ? 0 : frame.count, 0.0f);
  const SpriteBatch batch{x->values, y->values, z ? std::span<const float>(z->values) : std::span<const float>(zeros),
                          colours, radius};
  RenderView view = makeView(settings, framing, context.dimension, radius, context.world);
  view.backdrop = context.backdrop;
  return renderSprites(batch, view);
}

}  // namespace molten
