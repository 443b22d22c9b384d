// The colour maps against known answers: the CIE fit and Planck's law against tabulated
// colorimetry, the temperature map's hue, monotone brightness and crust, degenerate ranges, and
// the same value keeping its colour across frames whose data ranges differ.
#include <gtest/gtest.h>

#include <cmath>

#include "pipeline/preview_world.h"
#include "render/blackbody.h"
#include "render/preview.h"

namespace molten {
namespace {

double luminance(const Rgb& c) { return 0.2126 * c.r + 0.7152 * c.g + 0.0722 * c.b; }  // Rec. 709 Y

TEST(RenderColour, ColourMatchingFitMatchesTheCieTable) {
  // CIE 1931 2-degree table (CIE 15:2004): y-bar(555) = 1.0000, x-bar(600) = 1.0622,
  // z-bar(450) = 1.7721. Wyman et al. 2013 report the multi-lobe fit within about 1 % of the peaks.
  EXPECT_NEAR(colourMatching(555.0)[1], 1.0000, 0.02);
  EXPECT_NEAR(colourMatching(600.0)[0], 1.0622, 0.02);
  EXPECT_NEAR(colourMatching(450.0)[2], 1.7721, 0.04);
  EXPECT_LT(colourMatching(780.0)[1], 1e-3);
}

TEST(RenderColour, BlackbodyChromaticityMatchesTheStandardIlluminants) {
  // CIE illuminant A is by definition a Planckian radiator at 2856 K: (x, y) = (0.44757, 0.40745).
  const auto a = chromaticity(blackbodyXyz(2856.0));
  EXPECT_NEAR(a[0], 0.44757, 0.003);
  EXPECT_NEAR(a[1], 0.40745, 0.003);
  // D65 (0.3127, 0.3290) has a correlated colour temperature of 6504 K; it lies a little off the
  // Planckian locus, within 0.01 in both coordinates.
  const auto d65 = chromaticity(blackbodyXyz(6504.0));
  RecordProperty("x_6504", std::to_string(d65[0]));
  RecordProperty("y_6504", std::to_string(d65[1]));
  EXPECT_NEAR(d65[0], 0.3127, 0.01);
  EXPECT_NEAR(d65[1], 0.3290, 0.01);
  // and in linear sRGB (white point D65) it is close to white.
  const Rgb white = blackbodyHue(6504.0);
  EXPECT_GT(std::min({white.r, white.g, white.b}), 0.85);
}

TEST(RenderColour, LavaTemperaturesGlowRedToOrange) {
  const Rgb red = blackbodyHue(1000.0), orange = blackbodyHue(1400.0);
  EXPECT_FLOAT_EQ(red.r, 1.0f);
  EXPECT_GT(red.g, red.b);
  EXPECT_LT(red.g, 0.3f) << "1000 K is red-dominant";
  EXPECT_GT(orange.g, red.g) << "hotter is yellower";
  EXPECT_GT(orange.g, orange.b);
  // The map at 1000 K with a basalt solidus (1253 K, partly faded) stays red-dominant.
  const ColorMap map(ColorAttribute::Temperature, {300.0, 1423.0}, 1253.0);
  const Rgb c = map(1000.0);
  EXPECT_GT(c.r, c.g);
  EXPECT_GT(c.g, c.b);
}

TEST(RenderColour, TemperatureBrightnessRisesAndFadesToCrust) {
  const ColorMap map(ColorAttribute::Temperature, {300.0, 1423.0}, 1253.0);
  double previous = -1.0;
  for (double t = 300.0; t <= 2000.0; t += 5.0) {
    const double y = luminance(map(t));
    EXPECT_GE(y, previous) << "luminance falls at " << t << " K";
    if (t > kDraperPoint + 5.0) {
      EXPECT_GT(y, previous) << "flat at " << t << " K";
    }
    previous = y;
  }
  const Rgb crust = map(700.0);
  EXPECT_EQ(crust.r, kCrust.r);
  EXPECT_EQ(crust.g, kCrust.g);
  EXPECT_EQ(crust.b, kCrust.b);
  // The range's top is full exposure: the brightest channel reaches 1 over the crust.
  const Rgb top = map(1423.0);
  EXPECT_NEAR(std::max({top.r, top.g, top.b}), 1.0 + kCrust.r, 1e-3);
  // Below the solidus the glow fades: 100 K under it, more than a quarter of the light is gone.
  EXPECT_LT(luminance(map(1153.0)), 0.75 * luminance(map(1253.0)));
}

TEST(RenderColour, DegenerateRangesGiveAUniformMidColour) {
  const ColorMap age(ColorAttribute::Age, {2.0, 2.0}), speed(ColorAttribute::Speed, {0.0, 0.0});
  const Rgb a = age(2.0), mid = ageRamp(0.5);
  EXPECT_EQ(a.r, mid.r);
  EXPECT_EQ(a.g, mid.g);
  EXPECT_EQ(speed(0.0).b, speedRamp(0.5).b);
  EXPECT_LT(a.g, ageRamp(0.0).g) << "not the young (yellow) end";
  // A degenerate temperature range still sets an exposure: its value is the brightest.
  const ColorMap t(ColorAttribute::Temperature, {1400.0, 1400.0}, 1253.0);
  const Rgb c = t(1400.0);
  EXPECT_TRUE(std::isfinite(c.r) && std::isfinite(c.g) && std::isfinite(c.b));
  EXPECT_NEAR(c.r, 1.0 + kCrust.r, 1e-3);
  EXPECT_LT(c.g, 0.75f) << "orange, not yellow-white";
  const ColorMap cold(ColorAttribute::Temperature, {300.0, 300.0}, 1253.0);
  EXPECT_EQ(cold(300.0).r, kCrust.r);
}

ParticleFrame ages(const std::vector<float>& xs, const std::vector<float>& values) {
  ParticleFrame f;
  f.count = xs.size();
  f.columns = {{"x", false, xs, {}}, {"y", false, std::vector<float>(xs.size(), 0.0f), {}},
               {"z", false, std::vector<float>(xs.size(), 0.0f), {}}, {"age", false, values, {}}};
  return f;
}

TEST(RenderColour, SameValueSameColourAcrossFramesWithAFilmRange) {
  PreviewSettings s;
  s.width = 160;
  s.height = 90;
  s.ground = false;
  s.radius = 0.05;
  s.camera = CameraSettings{Vec3{{0.0, -3.0, 0.0}}, Vec3{}, Vec3{{0.0, 0.0, 1.0}}, 40.0};
  // The particle in the middle has age 5 s in both frames; the others span 0..10 s, then 0..20 s.
  const ParticleFrame a = ages({-0.6f, 0.0f, 0.6f}, {0.0f, 5.0f, 10.0f});
  const ParticleFrame b = ages({-0.6f, 0.0f, 0.6f}, {0.0f, 5.0f, 20.0f});
  PreviewContext film{3, 0.1, Bounds{Vec3{{-1.0, -1.0, -1.0}}, Vec3{{1.0, 1.0, 1.0}}}, nullptr, ValueRange{0.0, 20.0}};
  const auto centre = [&](const PreviewContext& c, const ParticleFrame& f) {
    return renderPreview(f, s, c).value().pixel(80, 45);
  };
  EXPECT_EQ(centre(film, a), centre(film, b));
  PreviewContext alone = film;
  alone.range.reset();  // each frame's own range: the same age changes colour
  EXPECT_NE(centre(alone, a), centre(alone, b));
}

TEST(RenderColour, RunRangesArePhysical) {
  Scene scene;
  scene.time.fps = 24.0;
  scene.time.frames = 48;
  EmitterDesc box;
  box.kind = EmitterKind::Box;
  box.min = {0.0, 0.0, 0.0};
  box.max = {0.5, 0.5, 1.0};
  scene.emitters.push_back(box);
  EXPECT_DOUBLE_EQ(physicalRange(scene, ColorAttribute::Age).max, 2.0);
  // Free fall through the 1 m the material spans along gravity: sqrt(2 g H).
  EXPECT_NEAR(physicalRange(scene, ColorAttribute::Speed).max, std::sqrt(2.0 * 9.81 * 1.0), 1e-9);
  EXPECT_EQ(physicalRange(scene, ColorAttribute::Speed).min, 0.0);
  ThermalSettings thermal;
  thermal.surface.ambientTemperature = 290.0;
  thermal.material.eruptionTemperature = 1420.0;
  scene.thermal = thermal;
  EXPECT_DOUBLE_EQ(physicalRange(scene, ColorAttribute::Temperature).min, 290.0);
  EXPECT_DOUBLE_EQ(physicalRange(scene, ColorAttribute::Temperature).max, 1420.0);
  EXPECT_DOUBLE_EQ(sceneSolidus(scene), thermal.material.solidusTemperature);
}

}  // namespace
}  // namespace molten
