// The colliders in the preview against known answers: terrain fills the view under the flow and
// nothing does without it, a keyframed body's pixels move by its projected displacement, every
// collider kind is drawn where it stands, a tank shows its contents, 2D colliders are outlined,
// and the image is the same at any thread count.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "core/parallel.h"
#include "pipeline/preview_world.h"
#include "render/preview.h"

namespace molten {
namespace {

constexpr double kFov = 30.0;  ///< degrees, vertical

ParticleFrame particles(const std::vector<Vec3>& xs) {
  ParticleFrame f;
  f.count = xs.size();
  for (const char* n : {"x", "y", "z", "age"}) f.columns.push_back({n, false, std::vector<float>(xs.size(), 0.0f), {}});
  for (std::size_t i = 0; i < xs.size(); ++i)
    for (int k = 0; k < 3; ++k) f.columns[std::size_t(k)].values[i] = float(xs[i][k]);
  return f;
}

PreviewSettings view(const Vec3& eye, const Vec3& target, int width = 320, int height = 240) {
  PreviewSettings s;
  s.width = width;
  s.height = height;
  s.radius = 0.03;
  s.range = ValueRange{0.0, 1.0};
  s.camera = CameraSettings{eye, target, Vec3{{0.0, 0.0, 1.0}}, kFov};
  return s;
}

/// A preview context with its framing and world (the other fields at their defaults).
PreviewContext framed(int dimension, double spacing, const Bounds& framing, const WorldFrame* world) {
  PreviewContext context;
  context.dimension = dimension;
  context.particleSpacing = spacing;
  context.framing = framing;
  context.world = world;
  return context;
}

Image render(const std::vector<Vec3>& xs, const PreviewSettings& s, const WorldFrame* world, int dimension = 3) {
  PreviewContext context = framed(dimension, 0.06, Bounds{Vec3{{-1.0, -1.0, -0.2}}, Vec3{{1.0, 1.0, 0.6}}}, world);
  auto image = renderPreview(particles(xs), s, context);
  EXPECT_TRUE(image.ok()) << (image.ok() ? "" : image.error().message);
  return image.ok() ? image.value() : Image{};
}

/// Rock is neutral (the albedo's channels within 12 % of each other) and brighter than the sky.
bool rockColoured(const Image& img, int x, int y) {
  const auto p = img.pixel(x, y);
  const double r = linearFromSrgb(p[0] / 255.0), g = linearFromSrgb(p[1] / 255.0), b = linearFromSrgb(p[2] / 255.0);
  const double hi = std::max({r, g, b}), lo = std::min({r, g, b});
  return hi > 0.02 && hi - lo < 0.12 * hi && r >= b;
}

int countRock(const Image& img, int x0, int x1, int y0, int y1) {
  int n = 0;
  for (int y = y0; y < y1; ++y)
    for (int x = x0; x < x1; ++x) n += rockColoured(img, x, y);
  return n;
}

std::shared_ptr<const HeightGrid> hill() {
  // 4 m x 4 m, a Gaussian hill 0.5 m high and 0.6 m wide on flat ground at z = 0.
  const int n = 41;
  std::vector<double> h(std::size_t(n * n));
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      const double x = -2.0 + 0.1 * i, y = -2.0 + 0.1 * j;
      h[std::size_t(j * n + i)] = 0.5 * std::exp(-(x * x + y * y) / (2.0 * 0.6 * 0.6));
    }
  return std::make_shared<HeightGrid>(n, n, -2.0, -2.0, 0.1, std::move(h));
}

Collider<3> terrain() {
  Collider<3> c;
  c.shape = ColliderShape::Heightfield;
  c.terrain = hill();
  return c;
}

TEST(RenderWorld, TerrainFillsTheViewUnderTheFlow) {
  // Looking down at 45 degrees: every ray of the 30 degree view meets the ground within 8 m.
  const PreviewSettings s = view(Vec3{{0.0, -3.0, 3.0}}, Vec3{});
  std::vector<Vec3> flow;
  for (int i = 0; i < 40; ++i) flow.push_back(Vec3{{-0.5 + 0.025 * i, -0.6, 0.25}});
  const World world({terrain()}, {});
  const WorldFrame posed = world.at(0.0);
  const Image with = render(flow, s, &posed), without = render(flow, s, nullptr);
  // The lower half, below the flow: ground on every pixel with the terrain, none without.
  const int region = s.width * (s.height / 2);
  const int rock = countRock(with, 0, s.width, s.height / 2, s.height);
  RecordProperty("rock_pixels", rock);
  RecordProperty("region_pixels", region);
  EXPECT_GT(rock, int(0.97 * region)) << rock << " of " << region;
  EXPECT_EQ(countRock(without, 0, s.width, s.height / 2, s.height), 0);
  EXPECT_TRUE(posed.floor) << "a terrain is the floor: no checker ground";
}

/// Centroid (px) of the pixels that differ from `empty`.
std::array<double, 3> centroid(const Image& img, const Image& empty) {
  double sx = 0.0, sy = 0.0, n = 0.0;
  for (int y = 0; y < img.height; ++y)
    for (int x = 0; x < img.width; ++x)
      if (img.pixel(x, y) != empty.pixel(x, y)) sx += x + 0.5, sy += y + 0.5, n += 1.0;
  return {sx / std::max(n, 1.0), sy / std::max(n, 1.0), n};
}

TEST(RenderWorld, KeyframedColliderMovesByItsProjectedShift) {
  // A ball of radius 0.3 m keyed from x = 0 (t = 0) to x = 1 m (t = 1 s), seen from 4 m along +y.
  Collider<3> ball;
  ball.shape = ColliderShape::Sphere;
  ball.radius = 0.3;
  ball.motion.keys = {{0.0, Vec3{}, Vec3{}}, {1.0, Vec3{{1.0, 0.0, 0.0}}, Vec3{}}};
  ball.advance(0.0);  // the pose at t = 0, as the simulation starts it
  const World world({ball}, {});
  PreviewSettings s = view(Vec3{{0.0, -4.0, 0.0}}, Vec3{});
  s.ground = false;
  const WorldFrame a = world.at(0.25), b = world.at(0.75);
  const Image empty = render({}, s, nullptr);
  const auto ca = centroid(render({}, s, &a), empty), cb = centroid(render({}, s, &b), empty);
  // Pinhole projection: 0.5 m across at 4 m depth moves focal * 0.5 / 4 pixels, focal = (h/2) / tan(fov/2).
  const double focal = 0.5 * s.height / std::tan(0.5 * kFov * std::numbers::pi / 180.0);
  const double expected = focal * 0.5 / 4.0;
  RecordProperty("shift_px", std::to_string(cb[0] - ca[0]));
  RecordProperty("expected_px", std::to_string(expected));
  EXPECT_GT(ca[2], 1000.0) << "the ball covers its disc";
  EXPECT_NEAR(cb[0] - ca[0], expected, 0.02 * expected) << "expected " << expected << " px";
  EXPECT_NEAR(cb[1] - ca[1], 0.0, 0.5);
  EXPECT_NEAR(cb[2], ca[2], 0.03 * ca[2]) << "same size at the same depth";
}

TriangleMesh cube(const Vec3& center, double half) {
  TriangleMesh m;
  for (int k = 0; k < 8; ++k)
    m.vertices.push_back(center + half * Vec3{{(k & 1) ? 1.0 : -1.0, (k & 2) ? 1.0 : -1.0, (k & 4) ? 1.0 : -1.0}});
  // Outward-facing (counter-clockwise seen from outside) faces of the cube.
  m.triangles = {{0, 2, 1}, {1, 2, 3}, {4, 5, 6}, {5, 7, 6}, {0, 1, 4}, {1, 5, 4},
                 {2, 6, 3}, {3, 6, 7}, {0, 4, 2}, {2, 4, 6}, {1, 3, 5}, {3, 7, 5}};
  return m;
}

/// Projected pixel of a world point through the settings' camera.
std::array<int, 2> project(const PreviewSettings& s, const Vec3& p) {
  const Camera cam = Camera::perspective(*s.camera, s.width, s.height);
  const Vec3 c = cam.toCamera(p);
  const double focal = 0.5 * s.height / std::tan(0.5 * s.camera->fovDegrees * std::numbers::pi / 180.0);
  return {int(0.5 * s.width + focal * c[0] / c[2]), int(0.5 * s.height - focal * c[1] / c[2])};
}

TEST(RenderWorld, EveryColliderKindIsDrawnWhereItStands) {
  PreviewSettings s = view(Vec3{{0.0, -6.0, 2.5}}, Vec3{{0.0, 0.0, 0.3}}, 480, 270);
  s.ground = false;
  std::vector<Collider<3>> kinds(5);
  kinds[0].shape = ColliderShape::Box;
  kinds[0].point = Vec3{{-1.6, 0.0, 0.3}};
  kinds[0].halfExtents = Vec3{{0.3, 0.3, 0.3}};
  kinds[1].shape = ColliderShape::Sphere;
  kinds[1].point = Vec3{{-0.8, 0.0, 0.3}};
  kinds[1].radius = 0.3;
  kinds[2].shape = ColliderShape::Capsule;
  kinds[2].point = Vec3{{0.0, 0.0, 0.1}};
  kinds[2].pointB = Vec3{{0.0, 0.0, 0.6}};
  kinds[2].radius = 0.2;
  kinds[3].shape = ColliderShape::Mesh;
  kinds[3].mesh = std::make_shared<SdfGrid>(SdfGrid::fromMesh(cube(Vec3{{0.8, 0.0, 0.3}}, 0.3), 0.03, 0.1));
  kinds[4].shape = ColliderShape::Plane;
  kinds[4].point = Vec3{};
  kinds[4].normal = Vec3{{0.0, 0.0, 1.0}};
  const Vec3 centres[] = {kinds[0].point, kinds[1].point, Vec3{{0.0, 0.0, 0.35}}, Vec3{{0.8, 0.0, 0.3}},
                          Vec3{{1.6, -1.0, 0.0}}};
  for (std::size_t k = 0; k < kinds.size(); ++k) {
    const World world({kinds[k]}, {});
    const WorldFrame posed = world.at(0.0);
    const Image img = render({}, s, &posed);
    const auto p = project(s, centres[k]);
    // A 9 x 9 pixel window on the shape's projected centre is rock, and the top corner stays sky.
    EXPECT_EQ(countRock(img, p[0] - 4, p[0] + 5, p[1] - 4, p[1] + 5), 81) << "collider kind " << k;
    EXPECT_FALSE(rockColoured(img, 2, 2)) << "collider kind " << k;
  }
}

TEST(RenderWorld, TankShowsItsFloorAndContentsNotItsNearWalls) {
  Collider<3> tank;
  tank.shape = ColliderShape::Box;
  tank.inside = true;
  tank.point = Vec3{{0.0, 0.0, 0.5}};
  tank.halfExtents = Vec3{{1.0, 1.0, 0.5}};
  const World world({tank}, {});
  const WorldFrame posed = world.at(0.0);
  const PreviewSettings s = view(Vec3{{0.0, -4.0, 3.0}}, Vec3{{0.0, 0.0, 0.3}});
  std::vector<Vec3> blob;
  for (int i = 0; i < 5; ++i)
    for (int j = 0; j < 5; ++j) blob.push_back(Vec3{{-0.12 + 0.06 * i, -0.12 + 0.06 * j, 0.03}});
  const Image img = render(blob, s, &posed), empty = render({}, s, &posed);
  const auto p = project(s, Vec3{{0.0, 0.0, 0.03}});
  EXPECT_NE(img.pixel(p[0], p[1]), empty.pixel(p[0], p[1])) << "the particles on the floor are in view";
  EXPECT_TRUE(rockColoured(empty, p[0], p[1])) << "the tank's floor";
  const auto wall = project(s, Vec3{{0.0, 1.0, 0.8}});
  EXPECT_TRUE(rockColoured(empty, wall[0], wall[1])) << "the far wall";
  EXPECT_TRUE(posed.floor);
}

TEST(RenderWorld, TwoDimensionalCollidersAreOutlined) {
  // The floor y = 0 of a 2D scene: below it the solid (dim), on it the line (bright rock).
  Collider<2> floor;
  floor.shape = ColliderShape::Plane;
  floor.point = Vec2{};
  floor.normal = Vec2{{0.0, 1.0}};
  const World world({}, {floor});
  const WorldFrame posed = world.at(0.0);
  PreviewSettings s;
  s.width = 200;
  s.height = 200;
  s.range = ValueRange{0.0, 1.0};
  PreviewContext context = framed(2, 0.05, Bounds{Vec3{{-1.0, -1.0, 0.0}}, Vec3{{1.0, 1.0, 0.0}}}, &posed);
  auto img = renderPreview(particles({Vec3{{0.0, 0.5, 0.0}}}), s, context);
  ASSERT_TRUE(img.ok()) << img.error().message;
  // The framing is square and centred on y = 0: the line covers the two middle rows (1.5 px wide).
  const auto red = [&](int x, int y) { return linearFromSrgb(img->pixel(x, y)[0] / 255.0); };
  int line = 0, solid = 0, fluid = 0;
  for (int x = 0; x < s.width; ++x) {
    line += std::abs(red(x, s.height / 2 - 1) - kRockAlbedo.r) < 0.01 && std::abs(red(x, s.height / 2) - kRockAlbedo.r) < 0.01;
    solid += std::abs(red(x, s.height - 10) - 0.45 * kRockAlbedo.r) < 0.01;
    fluid += rockColoured(img.value(), x, 10);
  }
  EXPECT_EQ(line, s.width);
  EXPECT_EQ(solid, s.width);
  EXPECT_EQ(fluid, 0);
}

TEST(RenderWorld, SameImageAtAnyThreadCount) {
  const World world({terrain()}, {});
  const WorldFrame posed = world.at(0.0);
  const PreviewSettings s = view(Vec3{{1.0, -3.0, 2.0}}, Vec3{});
  std::vector<Vec3> flow;
  for (int i = 0; i < 200; ++i) flow.push_back(Vec3{{-0.5 + 0.005 * i, 0.1 * std::sin(i), 0.55}});
  Image serial;
  {
    ThreadLimit one(1);
    serial = render(flow, s, &posed);
  }
  EXPECT_EQ(serial.rgb, render(flow, s, &posed).rgb);
}

TEST(RenderWorld, StillCollidersAreDrawnOnceAndMovingOnesEveryFrame) {
  const World world({terrain()}, {});
  const WorldFrame posed = world.at(0.0);
  const PreviewSettings s = view(Vec3{{1.0, -3.0, 2.0}}, Vec3{});
  BackdropCache cache;
  PreviewContext cached = framed(3, 0.06, Bounds{Vec3{{-1.0, -1.0, -0.2}}, Vec3{{1.0, 1.0, 0.6}}}, &posed);
  cached.backdrop = &cache;
  const std::vector<Vec3> a = {Vec3{{0.0, 0.0, 0.6}}}, b = {Vec3{{0.2, 0.1, 0.6}}};
  // Byte for byte what each frame draws alone.
  EXPECT_EQ(renderPreview(particles(a), s, cached).value().rgb, render(a, s, &posed).rgb);
  EXPECT_EQ(renderPreview(particles(b), s, cached).value().rgb, render(b, s, &posed).rgb);
  int draws = 0;
  const auto draw = [&draws] { ++draws; return Backdrop{}; };
  RenderView one = makeView(s, *cached.framing, 3, 0.03, &posed), other = one;
  other.fogDistance *= 2.0;
  BackdropCache counting;
  counting.get(one, draw);
  counting.get(one, draw);
  EXPECT_EQ(draws, 1) << "the same view: drawn once";
  counting.get(other, draw);
  EXPECT_EQ(draws, 2) << "another view: drawn again";
  // A keyframed ball is drawn at each frame's pose even with a cache.
  Collider<3> ball;
  ball.shape = ColliderShape::Sphere;
  ball.radius = 0.3;
  ball.motion.keys = {{0.0, Vec3{}, Vec3{}}, {1.0, Vec3{{1.0, 0.0, 0.0}}, Vec3{}}};
  ball.advance(0.0);
  const World moving({ball}, {});
  const WorldFrame early = moving.at(0.0), late = moving.at(1.0);
  EXPECT_FALSE(early.still);
  BackdropCache movingCache;
  PreviewContext first = cached, second = cached;
  first.world = &early;
  second.world = &late;
  first.backdrop = second.backdrop = &movingCache;
  EXPECT_EQ(renderPreview(particles(a), s, first).value().rgb, render(a, s, &early).rgb);
  EXPECT_EQ(renderPreview(particles(a), s, second).value().rgb, render(a, s, &late).rgb);
  EXPECT_NE(render(a, s, &early).rgb, render(a, s, &late).rgb);
}

TEST(RenderWorld, FrameTimeComesFromTheFrameElseTheFrameRate) {
  ParticleFrame f;
  f.comments = {"molten particle cache", "frame 12", "time 0.51875"};
  EXPECT_DOUBLE_EQ(frameTime(f, 12, 24.0), 0.51875);
  f.comments = {"frame 12"};
  EXPECT_DOUBLE_EQ(frameTime(f, 12, 24.0), 0.5);
}

TEST(RenderWorld, SceneWorldPosesTheScenesColliders) {
  Scene scene;
  ColliderDesc moving;
  moving.shape = ColliderShape::Sphere;
  moving.radius = 0.2;
  moving.keys = {{0.0, Vec3{}, Vec3{}}, {2.0, Vec3{{0.0, 2.0, 0.0}}, Vec3{}}};
  scene.colliders.push_back(moving);
  const World world = sceneWorld(scene);
  const WorldFrame at1 = world.at(1.0);
  ASSERT_EQ(at1.solids.size(), 1u);
  EXPECT_NEAR(at1.solids[0].body.motion.worldFromLocal(Vec3{})[1], 1.0, 1e-12);
  EXPECT_FALSE(at1.floor);
}

}  // namespace
}  // namespace molten
