#include "render/colormap.h"

#include <algorithm>
#include <array>
#include <cmath>

#include "render/blackbody.h"

namespace molten {
namespace {

constexpr double kGlowStep = 5.0;        ///< K, at most, between entries of the glow table
constexpr double kMinGlowSpan = 50.0;    ///< K: the exposure's top stays this far above the Draper point
constexpr double kGlowOverrange = 1000.0;  ///< K the table reaches past the range's top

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

Rgb blackbodyHue(double kelvin) {
  const auto c = linearSrgbFromXyz(blackbodyXyz(kelvin));
  const double r = std::max(c[0], 0.0), g = std::max(c[1], 0.0), b = std::max(c[2], 0.0);
  const double top = std::max({r, g, b});
  return {float(r / top), float(g / top), float(b / top)};
}

ColorMap::ColorMap(ColorAttribute attribute, ValueRange range, double solidus)
    : attribute_(attribute), range_(range), solidus_(solidus) {
  if (attribute_ != ColorAttribute::Temperature) return;
  // Full brightness at the range's top, which stays a little above the Draper point so that the
  // log scale has a span; the table reaches past it for material hotter than the range.
  const double top = std::max(range_.max, kDraperPoint + kMinGlowSpan);
  const double dark = blackbodyXyz(kDraperPoint)[1], bright = blackbodyXyz(top)[1];
  const double decades = std::log(bright / dark);
  // Entries fall on the Draper point and on the top itself, so the top is exactly full brightness.
  step_ = (top - kDraperPoint) / std::ceil((top - kDraperPoint) / kGlowStep);
  const int entries = int(std::ceil((top + kGlowOverrange - kDraperPoint) / step_)) + 1;
  for (int k = 0; k < entries; ++k) {
    const double t = kDraperPoint + k * step_;
    const double level = std::clamp(std::log(blackbodyXyz(t)[1] / dark) / decades, 0.0, 1.0);
    const double fade = solidus_ > kDraperPoint ? std::clamp((t - kDraperPoint) / (solidus_ - kDraperPoint), 0.0, 1.0) : 1.0;
    // Squared: the log scale alone leaves a solidus-hot crust nearly as bright as the eruption.
    const float s = float(fade * level * level);
    const Rgb hue = blackbodyHue(t);
    glow_.push_back({hue.r * s, hue.g * s, hue.b * s});
  }
}

Rgb ColorMap::glow(double kelvin) const {
  const double at = (kelvin - kDraperPoint) / step_;
  if (!(at > 0.0)) return {};  // also NaN
  const std::size_t k = std::size_t(at);
  if (k + 1 >= glow_.size()) return glow_.back();
  return lerp(glow_[k], glow_[k + 1], at - double(k));
}

Rgb ColorMap::operator()(double value) const {
  if (attribute_ == ColorAttribute::Temperature) {
    const Rgb g = glow(value);
    return {kCrust.r + g.r, kCrust.g + g.g, kCrust.b + g.b};
  }
  const double width = range_.max - range_.min;
  // A degenerate range (all particles alike) shows the ramp's middle rather than dividing by zero.
  const double t = width > 0.0 ? std::clamp((value - range_.min) / width, 0.0, 1.0) : 0.5;
  return attribute_ == ColorAttribute::Age ? ageRamp(t) : speedRamp(t);
}

double linearFromSrgb(double encoded) {
  return encoded <= 0.04045 ? encoded / 12.92 : std::pow((encoded + 0.055) / 1.055, 2.4);
}

double srgbFromLinear(double linear) {
  linear = std::clamp(linear, 0.0, 1.0);
  return linear <= 0.0031308 ? 12.92 * linear : 1.055 * std::pow(linear, 1.0 / 2.4) - 0.055;
}

}  // namespace molten
