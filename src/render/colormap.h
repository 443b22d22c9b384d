#pragma once
// Colour maps of the preview renderer: a particle attribute value -> linear RGB in [0, 1].
// "age" follows the seed report's Figure 1 (young bright yellow-orange, darker = older),
// "temperature" approximates incandescence from Kelvin, "speed" is a perceptual blue -> yellow map.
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

/// Temperatures map through this span when no range is given, so colours stay physical:
/// 500 K is unlit crust and 1500 K is yellow-white.
inline constexpr ValueRange kIncandescenceSpan{500.0, 1500.0};  ///< K

/// The three ramps over a normalised parameter t in [0, 1] (clamped).
Rgb ageRamp(double t);        ///< t = 0 youngest, 1 oldest
Rgb speedRamp(double t);      ///< t = 0 slowest, 1 fastest
Rgb incandescence(double kelvin);

/// One map with its range: value -> colour.
class ColorMap {
 public:
  ColorMap(ColorAttribute attribute, ValueRange range) : attribute_(attribute), range_(range) {}
  Rgb operator()(double value) const;
  ValueRange range() const { return range_; }

 private:
  ColorAttribute attribute_;
  ValueRange range_;
};

/// sRGB transfer functions (IEC 61966-2-1), for 8-bit output and for tests decoding it.
double linearFromSrgb(double encoded);
double srgbFromLinear(double linear);

}  // namespace molten
