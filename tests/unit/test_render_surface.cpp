// The surface rasteriser against known answers, without OpenVDB: a tessellated sphere covers the
// disc its silhouette projects to, its centre pixel is the vertex colour lit by the Lambert term
// of a face turned to the eye, the nearer of two surfaces wins, and the image is the same at 1
// and 2 threads. The OpenVDB path (particles -> mesh -> picture) is tested in tests/vdb.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <numbers>

#include "core/parallel.h"
#include "render/preview.h"

namespace molten {
namespace {

/// A UV sphere: `rings` latitude bands, `segments` longitudes, wound counter-clockwise from outside.
struct Tessellated {
  std::vector<std::array<float, 3>> vertices;
  std::vector<std::array<std::uint32_t, 3>> triangles;
};

Tessellated uvSphere(const Vec3& c, double r, int rings, int segments) {
  Tessellated m;
  for (int i = 0; i <= rings; ++i)
    for (int j = 0; j < segments; ++j) {
      const double theta = std::numbers::pi * i / rings, phi = 2.0 * std::numbers::pi * j / segments;
      m.vertices.push_back({float(c[0] + r * std::sin(theta) * std::cos(phi)),
                            float(c[1] + r * std::sin(theta) * std::sin(phi)), float(c[2] + r * std::cos(theta))});
    }
  const auto at = [segments](int i, int j) { return std::uint32_t(i * segments + (j % segments)); };
  for (int i = 0; i < rings; ++i)
    for (int j = 0; j < segments; ++j) {
      // theta grows downwards from the north pole, phi anticlockwise about z: (i, j), (i+1, j),
      // (i+1, j+1) turns anticlockwise seen from outside.
      if (i > 0) m.triangles.push_back({at(i, j), at(i + 1, j), at(i + 1, j + 1)});
      if (i + 1 < rings) m.triangles.push_back({at(i, j), at(i + 1, j + 1), at(i, j + 1)});
    }
  return m;
}

/// Looks along +y at the origin from 4 m, z up, no ground: the sphere on the sky.
RenderView skyView(int width, int height) {
  const CameraSettings cs{Vec3{{0.0, -4.0, 0.0}}, Vec3{}, Vec3{{0.0, 0.0, 1.0}}, 40.0};
  return {Camera::perspective(cs, width, height), false, 0.0, 0.1, 1e30, nullptr};
}

Image draw(const Tessellated& m, const Rgb& colour, const RenderView& view) {
  const std::vector<Rgb> colours(m.vertices.size(), colour);
  return renderSurface({m.vertices, m.triangles, colours}, view);
}

std::uint8_t srgb8(float linear) { return std::uint8_t(std::lround(255.0 * srgbFromLinear(linear))); }

constexpr int kWidth = 320, kHeight = 240;
constexpr double kRadius = 0.5, kDistance = 4.0;

TEST(RenderSurface, SphereCoversItsProjectedDisc) {
  const Image img = draw(uvSphere(Vec3{}, kRadius, 48, 96), {1.0f, 1.0f, 1.0f}, skyView(kWidth, kHeight));
  std::size_t covered = 0;
  for (std::size_t k = 0; k < img.rgb.size(); k += 3) covered += img.rgb[k + 1] > 100;  // the sky stays under 80
  // The silhouette of a sphere seen from distance D is a cone of half-angle asin(R / D): a disc of
  // radius f R / sqrt(D^2 - R^2) pixels, f = (H / 2) / tan(fov / 2).
  const double f = 0.5 * kHeight / std::tan(20.0 * std::numbers::pi / 180.0);
  const double r = f * kRadius / std::sqrt(kDistance * kDistance - kRadius * kRadius);
  const double disc = std::numbers::pi * r * r;
  std::printf("covered %zu pixels, disc %.1f (ratio %.4f)\n", covered, disc, covered / disc);
  // 96 segments inscribe the silhouette (cos(pi/96) = 0.9995 of the radius); the rest is the
  // pixel grid along the rim, about 2 r pi pixels at +-0.5 each: well under 2 %.
  EXPECT_NEAR(covered / disc, 1.0, 0.02);
}

TEST(RenderSurface, CentrePixelIsTheVertexColourLitFacingTheEye) {
  const Rgb colour{0.8f, 0.3f, 0.1f};
  const Image img = draw(uvSphere(Vec3{}, kRadius, 48, 96), colour, skyView(kWidth, kHeight));
  // At the image centre the surface faces the eye: camera-space normal (0, 0, -1) against the
  // key light (-0.45, 0.70, -0.55) / |.|, ambient 0.22.
  const double lit = 0.22 + 0.78 * 0.55 / std::sqrt(0.45 * 0.45 + 0.70 * 0.70 + 0.55 * 0.55);
  const std::size_t k = 3 * (std::size_t(kHeight / 2) * kWidth + kWidth / 2);
  EXPECT_NEAR(img.rgb[k], srgb8(float(colour.r * lit)), 2);
  EXPECT_NEAR(img.rgb[k + 1], srgb8(float(colour.g * lit)), 2);
  EXPECT_NEAR(img.rgb[k + 2], srgb8(float(colour.b * lit)), 2);
}

TEST(RenderSurface, NearerSurfaceWinsWhicheverIsDrawnFirst) {
  // A small red sphere in front of a big blue one, drawn in both orders.
  const Tessellated nearBall = uvSphere(Vec3{{0.0, -1.0, 0.0}}, 0.2, 16, 32), farBall = uvSphere(Vec3{}, kRadius, 16, 32);
  for (bool nearFirst : {true, false}) {
    Tessellated both = nearFirst ? nearBall : farBall;
    const Tessellated& second = nearFirst ? farBall : nearBall;
    const std::uint32_t offset = std::uint32_t(both.vertices.size());
    both.vertices.insert(both.vertices.end(), second.vertices.begin(), second.vertices.end());
    for (auto t : second.triangles) both.triangles.push_back({t[0] + offset, t[1] + offset, t[2] + offset});
    std::vector<Rgb> colours(both.vertices.size(), Rgb{0.0f, 0.0f, 1.0f});
    const std::size_t redFrom = nearFirst ? 0 : offset;
    for (std::size_t i = redFrom; i < redFrom + nearBall.vertices.size(); ++i) colours[i] = {1.0f, 0.0f, 0.0f};
    const Image img = renderSurface({both.vertices, both.triangles, colours}, skyView(kWidth, kHeight));
    const std::size_t k = 3 * (std::size_t(kHeight / 2) * kWidth + kWidth / 2);
    EXPECT_GT(img.rgb[k], 100) << "near first: " << nearFirst;
    EXPECT_LT(img.rgb[k + 2], 40) << "near first: " << nearFirst;
  }
}

TEST(RenderSurface, SameImageAtOneAndTwoThreads) {
  const Tessellated m = uvSphere(Vec3{{0.1, 0.0, 0.05}}, kRadius, 64, 128);
  std::vector<Rgb> colours(m.vertices.size());
  for (std::size_t i = 0; i < colours.size(); ++i)
    colours[i] = {float(i % 7) / 7.0f, float(i % 11) / 11.0f, float(i % 13) / 13.0f};
  const auto render = [&](int threads) {
    const ThreadLimit limit(threads);
    return renderSurface({m.vertices, m.triangles, colours}, skyView(640, 360)).rgb;
  };
  EXPECT_EQ(render(1), render(2));
}

}  // namespace
}  // namespace molten
