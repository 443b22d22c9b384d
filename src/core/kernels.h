#pragma once
// SPH smoothing kernels as small value types holding h (no statics).
// Legend: q = r/h, W = kernel value, gradW = its gradient with respect to x_i for r = x_i - x_j.
#include <numbers>

#include "core/vec.h"

namespace molten {

/// Cubic spline kernel with support radius h (Monaghan 1992, in the support-radius form used by
/// SPlisHSPlasH: W(q) = sigma (6(q^3 - q^2) + 1) for q <= 1/2, 2 sigma (1 - q)^3 for q <= 1).
template <int D>
struct CubicSplineKernel {
  double h;

  double normalisation() const {
    if constexpr (D == 2) return 40.0 / (7.0 * std::numbers::pi * h * h);
    else return 8.0 / (std::numbers::pi * h * h * h);
  }
  /// The spline at q = r / h < 1 with normalisation s, and its dW/dq: the pieces every caller
  /// shares (a loop over pairs hoists s). T is double or a GCC vector of doubles (the AVX2 pair
  /// build): the same operations in the same order, so both give the same bits.
  template <class T>
  static T valueAt(T s, T q) {
    return q <= 0.5 ? s * (6.0 * (q * q * q - q * q) + 1.0) : s * 2.0 * (1.0 - q) * (1.0 - q) * (1.0 - q);
  }
  template <class T>
  static T slopeAt(T s, T q) {
    return q <= 0.5 ? s * (18.0 * q * q - 12.0 * q) : -6.0 * s * (1.0 - q) * (1.0 - q);
  }
  double W(double r) const {
    const double q = r / h;
    if (q >= 1.0) return 0.0;
    return valueAt(normalisation(), q);
  }
  /// Gradient of W at r_ij = x_i - x_j.
  Vec<D> gradW(const Vec<D>& rij) const {
    const double r = norm(rij);
    const double q = r / h;
    if (q >= 1.0 || r < 1e-12 * h) return Vec<D>{};
    return rij * (slopeAt(normalisation(), q) / (h * r));
  }
};

/// Clavet et al. 2005 weights (unnormalised, Alg. 2): density (1-q)^2 and near density (1-q)^3.
inline double clavetDensityWeight(double q) { const double t = 1.0 - q; return t * t; }
inline double clavetNearDensityWeight(double q) { const double t = 1.0 - q; return t * t * t; }

}  // namespace molten
