#pragma once
// The colour of heat: Planck's law integrated against the CIE 1931 2-degree colour-matching
// functions, then XYZ -> linear sRGB. Used by the "temperature" colour map (colormap.h).
#include <array>

namespace molten {

/// Below the Draper point a body's glow is too faint to see (Draper 1847: ~798 K, 525 C).
inline constexpr double kDraperPoint = 798.0;  ///< K

using Xyz = std::array<double, 3>;

/// CIE 1931 2-degree colour-matching functions (x-bar, y-bar, z-bar) at a wavelength, from the
/// multi-lobe piecewise-Gaussian fit of Wyman, Sloan & Shirley 2013, "Simple Analytic
/// Approximations to the CIE XYZ Color Matching Functions", JCGT 2(2), eq. 2-4.
Xyz colourMatching(double nanometres);

/// Tristimulus values of a blackbody at `kelvin` (> 0): Planck's spectral radiance integrated
/// against colourMatching over 360..830 nm. One fixed, arbitrary scale for every temperature, so
/// the Y of two temperatures compare as their luminances.
Xyz blackbodyXyz(double kelvin);

/// Chromaticity (x, y) of XYZ.
std::array<double, 2> chromaticity(const Xyz& xyz);

/// Linear sRGB (IEC 61966-2-1, D65) of XYZ, unclamped: colours outside the gamut have a
/// negative channel.
std::array<double, 3> linearSrgbFromXyz(const Xyz& xyz);

}  // namespace molten
