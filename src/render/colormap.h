#pragma once
// Colour maps of the preview renderer: a particle attribute value -> linear RGB in [0, 1].
// "age" follows the seed report's Figure 1 (young bright yellow-orange, darker = older),
// "temperature" is incandescence (Planck's law seen through the CIE observer, blackbody.h) over a
// dark crust, "speed" is a perceptual blue -> yellow map.
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace molten {

struct Rgb {
  float r = 0.0f, g = 0.0f, b = 0.0f;  ///< linear (not sRGB), [0, 1]
};

enum class ColorAttribute { Age, Temperature, Speed };

/// Names as used in scene files and on the command line ("age", "temperature", "speed").
const std::vector<std::string>& colorAttributeNames();
std::string_view colorAttributeName(ColorAttribute attribute);
std::optional<ColorAttribute> colorAttributeFromName(std::string_view name);

struct ValueRange {
  double min = 0.0, max = 1.0;  ///< attribute units (s, K, m/s)
};

/// Minimum and maximum of the values ({0, 0} when empty).
ValueRange valueRange(std::span<const float> values);

/// Temperatures map through this span when neither the settings nor the film give a range.
inline constexpr ValueRange kIncandescenceSpan{500.0, 1500.0};  ///< K

/// Cold lava: the colour of a crust below any glow, lit (linear).
inline constexpr Rgb kCrust{0.018f, 0.016f, 0.015f};

/// The two ramps over a normalised parameter t in [0, 1] (clamped).
Rgb ageRamp(double t);        ///< t = 0 youngest, 1 oldest
Rgb speedRamp(double t);      ///< t = 0 slowest, 1 fastest

/// Hue of a blackbody at `kelvin` in linear sRGB, out-of-gamut channels clipped to 0 and the
/// largest channel scaled to 1.
Rgb blackbodyHue(double kelvin);

/// One map with its range: value -> colour.
///
/// age, speed: the range's [min, max] spans the ramp; a degenerate range (all values equal)
/// shows the ramp's middle. temperature: the crust colour plus the glow of a blackbody at the
/// particle's temperature, with the blackbody's hue and a brightness that rises with the log of
/// its luminance from 0 at the Draper point to 1 at the range's max (so the map's range sets the
/// exposure, and a degenerate range is still one); the glow fades out linearly from the solidus
/// down to the Draper point, so frozen lava turns to crust.
class ColorMap {
 public:
  ColorMap(ColorAttribute attribute, ValueRange range, double solidus = 0.0);
  Rgb operator()(double value) const;
  ValueRange range() const { return range_; }

 private:
  Rgb glow(double kelvin) const;

  ColorAttribute attribute_;
  ValueRange range_;
  double solidus_;        ///< K; at or below the Draper point: no fade
  double step_ = 1.0;      ///< K between glow_ entries
  std::vector<Rgb> glow_;  ///< temperature: the glow from the Draper point up, every step_
};

/// sRGB transfer functions (IEC 61966-2-1), for 8-bit output and for tests decoding it.
double linearFromSrgb(double encoded);
double srgbFromLinear(double linear);

}  // namespace molten
