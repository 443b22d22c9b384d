#pragma once
// Piecewise-linear curves of temperature (K) or age (s) -> value: the way a scene makes a model
// coefficient (Clavet sigma, beta, ...) follow the cooling state. Constant beyond the end keys.
#include <cmath>
#include <string>
#include <utility>
#include <vector>

#include "core/result.h"

namespace molten {

enum class CurveInput { Temperature, Age };

struct Curve {
  CurveInput input = CurveInput::Temperature;
  std::vector<std::pair<double, double>> keys;  ///< (input, value), input strictly increasing

  double operator()(double x) const;
};

/// Checks the keys: at least one, finite, inputs strictly increasing, values in [minValue, maxValue].
Status validateCurve(const Curve& c, double minValue, double maxValue = HUGE_VAL);

}  // namespace molten
