#include "render/colormap.h"

#include <algorithm>
#include <array>
#include <cmath>

namespace molten {
namespace {

struct Stop {
  double at;
  Rgb colour;
};

Rgb lerp(const Rgb& a, const Rgb& b, double s) {
  const float w = float(s);
  return {a.r + (b.r - a.r) * w, a.g + (b.g - a.g) * w, a.b + (b.b - a.b) * w};
}

/// Piecewise-linear ramp through stops sorted by `at`, clamped at both ends.
template <std::size_t N>
Rgb ramp(const std::array<Stop, N>& stops, double at) {
  if (!(at > stops.front().at)) return stops.front().colour;  // also catches NaN
  for (std::size_t k = 1; k < N; ++k)
    if (at <= stops[k].at)
      return lerp(stops[k - 1].colour, stops[k].colour, (at - stops[k - 1].at) / (stops[k].at - stops[k - 1].at));
  return stops.back().colour;
}

// Seed report, Figure 1: freshly emitted material is bright yellow-orange and darkens through
// red to a near-black crust as it ages. Linear RGB.
constexpr std::array<Stop, 4> kAgeStops{{{0.00, {1.00f, 0.60f, 0.08f}},
                                         {0.25, {0.90f, 0.25f, 0.020f}},
                                         {0.55, {0.35f, 0.035f, 0.006f}},
                                         {1.00, {0.035f, 0.010f, 0.007f}}}};

// Incandescence by Kelvin, linear RGB. Hue follows Planck's law qualitatively (visible glow starts
// near the Draper point, ~800 K, deep red, then orange and yellow-white towards 1500 K); the
// brightness is compressed for display, as an exposure would, so 1000 K lava is not black.
// Below the glow, a dark crust colour keeps cold material visible under the lights.
constexpr std::array<Stop, 8> kIncandescenceStops{{{500.0, {0.018f, 0.016f, 0.015f}},
                                                   {700.0, {0.025f, 0.012f, 0.008f}},
                                                   {800.0, {0.08f, 0.006f, 0.0f}},
                                                   {950.0, {0.35f, 0.025f, 0.0f}},
                                                   {1100.0, {0.80f, 0.12f, 0.005f}},
                                                   {1250.0, {1.00f, 0.35f, 0.04f}},
                                                   {1400.0, {1.00f, 0.65f, 0.22f}},
                                                   {1500.0, {1.00f, 0.85f, 0.55f}}}};

// A cividis-like map (Nunez, Anderton and Renslow 2018): blue to yellow, monotone lightness and
// readable with colour-vision deficiency. sRGB stops, interpolated in sRGB, then linearised.
constexpr std::array<Stop, 5> kSpeedStopsSrgb{{{0.00, {0.000f, 0.133f, 0.306f}},
                                               {0.25, {0.239f, 0.302f, 0.431f}},
                                               {0.50, {0.486f, 0.482f, 0.471f}},
                                               {0.75, {0.737f, 0.686f, 0.435f}},
                                               {1.00, {0.996f, 0.910f, 0.220f}}}};

}  // namespace

const std::vector<std::string>& colorAttributeNames() {
  static const std::vector<std::string> names{"age", "temperature", "speed"};
  return names;
}

std::string_view colorAttributeName(ColorAttribute attribute) {
  return colorAttributeNames()[std::size_t(attribute)];
}

std::optional<ColorAttribute> colorAttributeFromName(std::string_view name) {
  const auto& names = colorAttributeNames();
  for (std::size_t k = 0; k < names.size(); ++k)
    if (names[k] == name) return ColorAttribute(k);
  return std::nullopt;
}

ValueRange valueRange(std::span<const float> values) {
  if (values.empty()) return {0.0, 0.0};
  const auto [lo, hi] = std::minmax_element(values.begin(), values.end());
  return {double(*lo), double(*hi)};
}

Rgb ageRamp(double t) { return ramp(kAgeStops, t); }

Rgb speedRamp(double t) {
  const Rgb s = ramp(kSpeedStopsSrgb, t);
  return {float(linearFromSrgb(s.r)), float(linearFromSrgb(s.g)), float(linearFromSrgb(s.b))};
}

Rgb incandescence(double kelvin) { return ramp(kIncandescenceStops, kelvin); }

Rgb ColorMap::operator()(double value) const {
  const double width = range_.max - range_.min;
  // A degenerate range (all particles alike) shows the low end rather than dividing by zero.
  const double t = width > 0.0 ? std::clamp((value - range_.min) / width, 0.0, 1.0) : 0.0;
  switch (attribute_) {
    case ColorAttribute::Age: return ageRamp(t);
    case ColorAttribute::Speed: return speedRamp(t);
    case ColorAttribute::Temperature:
      return incandescence(kIncandescenceSpan.min + t * (kIncandescenceSpan.max - kIncandescenceSpan.min));
  }
  return {};
}

double linearFromSrgb(double encoded) {
  return encoded <= 0.04045 ? encoded / 12.92 : std::pow((encoded + 0.055) / 1.055, 2.4);
}

double srgbFromLinear(double linear) {
  linear = std::clamp(linear, 0.0, 1.0);
  return linear <= 0.0031308 ? 12.92 * linear : 1.055 * std::pow(linear, 1.0 / 2.4) - 0.055;
}

}  // namespace molten
