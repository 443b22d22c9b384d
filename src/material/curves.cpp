#include "material/curves.h"

#include <algorithm>
#include <cmath>

namespace molten {

double Curve::operator()(double x) const {
  if (keys.empty()) return 0.0;
  if (std::isnan(x)) return x;  // no key brackets NaN; the run's finite check reports it
  if (x <= keys.front().first) return keys.front().second;
  if (x >= keys.back().first) return keys.back().second;
  const auto hi = std::upper_bound(keys.begin(), keys.end(), x,
                                   [](double v, const std::pair<double, double>& k) { return v < k.first; });
  const auto lo = hi - 1;
  const double s = (x - lo->first) / (hi->first - lo->first);
  return lo->second + s * (hi->second - lo->second);
}

Status validateCurve(const Curve& c, double minValue, double maxValue) {
  if (c.keys.empty()) return Error{"needs at least one [input, value] key"};
  for (std::size_t k = 0; k < c.keys.size(); ++k) {
    const auto& [x, v] = c.keys[k];
    if (!std::isfinite(x) || !std::isfinite(v)) return Error{"key " + std::to_string(k) + " is not finite"};
    if (v < minValue) return Error{"key " + std::to_string(k) + ": value must be >= " + std::to_string(minValue)};
    if (v > maxValue) return Error{"key " + std::to_string(k) + ": value must be <= " + std::to_string(maxValue)};
    if (k > 0 && !(x > c.keys[k - 1].first))
      return Error{"key " + std::to_string(k) + ": inputs must be strictly increasing"};
  }
  return okStatus();
}

}  // namespace molten
