// `molten render --surface` end to end below the CLI: a lattice ball of particles, meshed through
// OpenVDB and drawn, covers the disc its surface projects to, is coloured by the colour map of
// its (uniform) attribute, and gives the same picture at 1 and 2 threads.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <numbers>

#include "core/parallel.h"
#include "pipeline/surface_preview.h"
#include "vdb_fixtures.h"

namespace molten {
namespace {

constexpr double kBallRadius = 0.5, kSpacing = 0.05, kDistance = 4.0;  // m
constexpr int kWidth = 320, kHeight = 240;
constexpr float kAge = 3.0f;  // s, every particle's

ParticleFrame uniformAgeBall() {
  ParticleFrame f = testing::latticeBall(kBallRadius, kSpacing);
  for (float& a : f.columns[6].values) a = kAge;
  return f;
}

/// Looks along +y at the ball's centre from 4 m, z up, no ground, colour range [0, 6] s.
PreviewSettings settings() {
  PreviewSettings s;
  s.width = kWidth;
  s.height = kHeight;
  s.ground = false;
  s.range = ValueRange{0.0, 6.0};
  s.camera = CameraSettings{Vec3{{0.0, -kDistance, 0.0}}, Vec3{}, Vec3{{0.0, 0.0, 1.0}}, 40.0};
  return s;
}

PreviewContext context(int dimension) {
  PreviewContext c;
  c.dimension = dimension;
  c.particleSpacing = kSpacing;
  return c;
}

const Image& ballImage() {
  static const Image img = [] {
    auto r = renderSurfacePreview(uniformAgeBall(), settings(), context(3));
    EXPECT_TRUE(r.ok()) << (r.ok() ? "" : r.error().message);
    return r.ok() ? r.value() : Image{};
  }();
  return img;
}

TEST(RenderSurfaceVdb, BallCoversTheDiscOfItsSurface) {
  const Image& img = ballImage();
  ASSERT_EQ(img.rgb.size(), std::size_t(3 * kWidth * kHeight));
  // The sky is one colour per row (a vertical gradient) and the ball is far from the left edge.
  std::size_t covered = 0;
  for (int y = 0; y < kHeight; ++y)
    for (int x = 0; x < kWidth; ++x)
      for (int c = 0; c < 3; ++c)
        if (img.rgb[3 * std::size_t(y * kWidth + x) + c] != img.rgb[3 * std::size_t(y * kWidth) + c]) {
          ++covered;
          break;
        }
  // The ball's silhouette: radius f R / sqrt(D^2 - R^2) pixels, f = (H / 2) / tan(fov / 2), for
  // R = 0.5 m, where the lattice ends. The preview's level set (a voxel per spacing, smoothed)
  // stands a fraction of a voxel inside a convex surface: the radius the pixels imply, R
  // sqrt(covered / disc), is held to 0.4 spacings (4 %) of R.
  const double f = 0.5 * kHeight / std::tan(20.0 * std::numbers::pi / 180.0);
  const double r = kBallRadius;
  const double disc = std::numbers::pi * std::pow(f * r / std::sqrt(kDistance * kDistance - r * r), 2);
  std::printf("surface covers %zu pixels, disc of a %.4f m ball %.1f (ratio %.4f)\n", covered, r, disc, covered / disc);
  EXPECT_NEAR(r * std::sqrt(covered / disc), r, 0.4 * kSpacing);
}

TEST(RenderSurfaceVdb, ColourIsTheColourMapOfTheAttribute) {
  const Image& img = ballImage();
  ASSERT_FALSE(img.rgb.empty());
  const Rgb mapped = ColorMap(ColorAttribute::Age, ValueRange{0.0, 6.0})(kAge);
  // At the image centre the surface faces the eye; the key light and ambient as in the renderer.
  const double lit = 0.22 + 0.78 * 0.55 / std::sqrt(0.45 * 0.45 + 0.70 * 0.70 + 0.55 * 0.55);
  const std::size_t k = 3 * (std::size_t(kHeight / 2) * kWidth + kWidth / 2);
  const auto srgb8 = [](double v) { return int(std::lround(255.0 * srgbFromLinear(v))); };
  // The meshed normal near the centre is within a few degrees of the view axis: +-4 levels.
  EXPECT_NEAR(img.rgb[k], srgb8(mapped.r * lit), 4);
  EXPECT_NEAR(img.rgb[k + 1], srgb8(mapped.g * lit), 4);
  EXPECT_NEAR(img.rgb[k + 2], srgb8(mapped.b * lit), 4);
}

TEST(RenderSurfaceVdb, SameImageAtOneAndTwoThreads) {
  const auto render = [](int threads) {
    const ThreadLimit limit(threads);
    auto r = renderSurfacePreview(uniformAgeBall(), settings(), context(3));
    return r.ok() ? r.value().rgb : std::vector<std::uint8_t>{};
  };
  const std::vector<std::uint8_t> one = render(1);
  ASSERT_FALSE(one.empty());
  EXPECT_EQ(one, render(2));
}

TEST(RenderSurfaceVdb, TwoDimensionalCacheIsAnError) {
  auto r = renderSurfacePreview(uniformAgeBall(), settings(), context(2));
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().message.find("3D"), std::string::npos) << r.error().message;
}

}  // namespace
}  // namespace molten
