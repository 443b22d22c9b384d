#include "render/blackbody.h"

#include <cmath>

namespace molten {
namespace {

constexpr double kSecondRadiation = 1.438776877e-2;  ///< c2 = h c / k_B, m K (CODATA 2018)
constexpr double kFirstNm = 360.0, kLastNm = 830.0, kStepNm = 5.0;  ///< the CMFs' tabulated span

/// Piecewise Gaussian of Wyman et al. 2013, eq. 1: different widths left and right of the peak.
double lobe(double nm, double peak, double left, double right) {
  const double s = (nm - peak) / (nm < peak ? left : right);
  return std::exp(-0.5 * s * s);
}

/// Planck's spectral radiance without its constant factor 2 h c^2: lambda^-5 / (exp(c2 / lambda T) - 1).
double planck(double metres, double kelvin) {
  return 1.0 / (std::pow(metres, 5) * std::expm1(kSecondRadiation / (metres * kelvin)));
}

}  // namespace

Xyz colourMatching(double nm) {
  // Wyman, Sloan & Shirley 2013, eq. 2 (x-bar), 3 (y-bar), 4 (z-bar), wavelengths in nm.
  const double x = 1.056 * lobe(nm, 599.8, 37.9, 31.0) + 0.362 * lobe(nm, 442.0, 16.0, 26.7) -
                   0.065 * lobe(nm, 501.1, 20.4, 26.2);
  const double y = 0.821 * lobe(nm, 568.8, 46.9, 40.5) + 0.286 * lobe(nm, 530.9, 16.3, 31.1);
  const double z = 1.217 * lobe(nm, 437.0, 11.8, 36.0) + 0.681 * lobe(nm, 459.0, 26.0, 13.8);
  return {x, y, z};
}

Xyz blackbodyXyz(double kelvin) {
  // Trapezoid rule in 5 nm steps, the spacing of the CIE tables; both factors are smooth at it.
  Xyz sum{};
  for (double nm = kFirstNm; nm <= kLastNm + 1e-9; nm += kStepNm) {
    const double w = (nm == kFirstNm || nm > kLastNm - 1e-9) ? 0.5 : 1.0;
    const double radiance = planck(nm * 1e-9, kelvin) * 1e-30;  // scaled to stay well inside double range
    const Xyz cmf = colourMatching(nm);
    for (int k = 0; k < 3; ++k) sum[std::size_t(k)] += w * radiance * cmf[std::size_t(k)];
  }
  return sum;
}

std::array<double, 2> chromaticity(const Xyz& c) {
  const double s = c[0] + c[1] + c[2];
  return {c[0] / s, c[1] / s};
}

std::array<double, 3> linearSrgbFromXyz(const Xyz& c) {
  // IEC 61966-2-1:1999, the XYZ (D65) to linear sRGB matrix.
  return {3.2406 * c[0] - 1.5372 * c[1] - 0.4986 * c[2], -0.9689 * c[0] + 1.8758 * c[1] + 0.0415 * c[2],
          0.0557 * c[0] - 0.2040 * c[1] + 1.0570 * c[2]};
}

}  // namespace molten
