#pragma once
// The declaration of a settings struct's keys: one FieldSpec row per key (name, unit, range,
// default, meaning). The scene parser (io/strict_json.h), the key reference, the Python keyword
// arguments and the models' own validation all read the same rows.
#include <array>
#include <cmath>
#include <functional>
#include <limits>
#include <optional>
#include <sstream>
#include <string>
#include <utility>
#include <variant>
#include <vector>

namespace molten {

class ObjectReader;

struct Range {
  double lo = -std::numeric_limits<double>::infinity();
  double hi = std::numeric_limits<double>::infinity();
  bool loOpen = false, hiOpen = false;
  bool contains(double v) const {
    return (loOpen ? v > lo : v >= lo) && (hiOpen ? v < hi : v <= hi);
  }
};
inline constexpr Range kPositive{0.0, std::numeric_limits<double>::infinity(), true, false};
inline constexpr Range kNonNegative{0.0, std::numeric_limits<double>::infinity(), false, false};
inline constexpr Range kUnit{0.0, 1.0, false, false};
inline constexpr Range kAny{};

/// A choice-valued field (an enum) of settings struct S.
template <class S>
struct ChoiceField {
  std::vector<std::string> names;
  std::function<void(S&, int)> set;
  std::function<int(const S&)> get;
};

/// A key whose value has structure of its own (a list of keyframes, a size turned into half
/// extents): the table declares it and documents it, `read` takes it apart. `type` names the
/// JSON value in the reference ("list of {time, rate}").
template <class S>
struct StructuredField {
  const char* type;
  std::function<void(const ObjectReader&, const char* key, S&, int dimension)> read;
};

/// A vector key: one number per scene dimension (2 or 3), stored with three components.
using VectorValue = std::array<double, 3>;

/// One key of a settings struct: the table drives parsing, validation and docs.
template <class S>
struct FieldSpec {
  const char* key;
  std::variant<double S::*, int S::*, bool S::*, ChoiceField<S>, VectorValue S::*, std::string S::*,
               std::optional<double> S::*, StructuredField<S>>
      target;
  const char* unit;
  Range range;  ///< numbers and every entry of a vector
  const char* doc;
  /// The default when the key is omitted and it derives from other keys, in words ("2 x
  /// particle_spacing"); the reference prints it instead of the struct's placeholder.
  const char* resolvedDefault = nullptr;
  bool required = false;  ///< omitting it is an error ("required" in the reference)
};

inline constexpr bool kRequired = true;

/// The first key whose value is not finite or outside its range ("" if none), with that range
/// in words: what a model's own validation (a host API without a scene file) reports.
template <class S>
std::pair<std::string, std::string> firstKeyOutOfRange(const S& s, const std::vector<FieldSpec<S>>& table) {
  const auto words = [](const Range& r) {
    std::ostringstream o;
    if (std::isfinite(r.lo)) o << (r.loOpen ? "> " : ">= ") << r.lo;
    if (std::isfinite(r.hi)) o << (std::isfinite(r.lo) ? ", " : "") << (r.hiOpen ? "< " : "<= ") << r.hi;
    return o.str();
  };
  for (const FieldSpec<S>& f : table) {
    double v = 0.0;
    if (auto* d = std::get_if<double S::*>(&f.target)) v = s.*(*d);
    else if (auto* i = std::get_if<int S::*>(&f.target)) v = double(s.*(*i));
    else continue;
    if (!std::isfinite(v) || !f.range.contains(v)) {
      const std::string range = words(f.range);
      return {f.key, range.empty() ? "finite" : "finite and " + range};
    }
  }
  return {};
}

}  // namespace molten
