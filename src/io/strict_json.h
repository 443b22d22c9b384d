#pragma once
// Strict reading of JSON settings: every key is either consumed or an error; wrong types,
// non-finite numbers and out-of-range values are errors naming the file and the key path.
// Settings structs describe their keys once in a FieldSpec table, which drives parsing, range
// validation and the generated key reference (`molten keys`).
#include <array>
#include <functional>
#include <limits>
#include <set>
#include <span>
#include <stdexcept>
#include <string>
#include <variant>
#include <vector>

#include <nlohmann/json.hpp>

#include "core/field_spec.h"

namespace molten {

/// ">= 0.0, <= 1.0" (numbers as JSON writes them), "any" for an unbounded range.
std::string describe(const Range& range);

/// Thrown inside parsers only; converted to Result/Error at the library boundary.
struct SettingsError : std::runtime_error {
  using std::runtime_error::runtime_error;
};
/// Text that is not JSON at all (as opposed to JSON the limits or strictness refuse).
struct JsonSyntaxError : SettingsError {
  using SettingsError::SettingsError;
};

class ObjectReader {
 public:
  ObjectReader(const nlohmann::json& object, std::string file, std::string path);

  bool has(const std::string& key) const;
  double number(const std::string& key, Range range = kAny) const;
  double number(const std::string& key, double fallback, Range range) const;
  int integer(const std::string& key, Range range = kAny) const;
  int integer(const std::string& key, int fallback, Range range) const;
  bool boolean(const std::string& key, bool fallback) const;
  std::string string(const std::string& key) const;
  std::string string(const std::string& key, const std::string& fallback) const;
  /// One of names (scene files use names, never integer codes).
  std::string choice(const std::string& key, const std::vector<std::string>& names) const;
  std::string choice(const std::string& key, const std::vector<std::string>& names,
                     const std::string& fallback) const;
  /// A numeric array of exactly `size` finite entries.
  std::array<double, 3> vector(const std::string& key, int size) const;
  std::array<double, 3> vector(const std::string& key, int size, std::array<double, 3> fallback) const;
  ObjectReader object(const std::string& key) const;
  std::vector<ObjectReader> objects(const std::string& key) const;  ///< array of objects
  std::vector<std::string> strings(const std::string& key) const;
  /// Errors for every key that was never read.
  void finish() const;

  [[noreturn]] void fail(const std::string& key, const std::string& problem) const;
  std::string keyPath(const std::string& key) const;
  const std::string& file() const { return file_; }
  const std::string& path() const { return path_; }
  const nlohmann::json& json() const { return *json_; }

 private:
  const nlohmann::json& at(const std::string& key) const;
  const nlohmann::json* json_;
  std::string file_, path_;
  mutable std::set<std::string> used_;
};

/// A direction read from `key` made unit length (the first `dimension` entries); the zero vector is an error.
void normaliseVector(const ObjectReader& reader, const std::string& key, VectorValue& v, int dimension);

/// Reads the table's keys that are present (and fails on a missing required one); a key that is
/// absent keeps the value already in `settings`, so callers preset context-dependent defaults.
/// Vector keys take `dimension` numbers.
template <class S>
void readFields(const ObjectReader& reader, S& settings, std::span<const FieldSpec<S>> table, int dimension = 3) {
  for (const FieldSpec<S>& f : table) {
    if (!f.required && !reader.has(f.key)) continue;  // a required key's getter reports it missing
    if (auto* d = std::get_if<double S::*>(&f.target)) settings.*(*d) = reader.number(f.key, f.range);
    else if (auto* i = std::get_if<int S::*>(&f.target)) settings.*(*i) = reader.integer(f.key, f.range);
    else if (auto* b = std::get_if<bool S::*>(&f.target)) settings.*(*b) = reader.boolean(f.key, false);
    else if (auto* o = std::get_if<std::optional<double> S::*>(&f.target)) settings.*(*o) = reader.number(f.key, f.range);
    else if (auto* t = std::get_if<std::string S::*>(&f.target)) settings.*(*t) = reader.string(f.key);
    else if (auto* v = std::get_if<VectorValue S::*>(&f.target)) {
      settings.*(*v) = reader.vector(f.key, dimension);
      for (int k = 0; k < dimension; ++k)
        if (!f.range.contains((settings.*(*v))[k]))
          reader.fail(f.key, "every entry must be " + describe(f.range));
    } else if (auto* c = std::get_if<ChoiceField<S>>(&f.target)) {
      const std::string value = reader.choice(f.key, c->names);
      for (std::size_t k = 0; k < c->names.size(); ++k)
        if (c->names[k] == value) c->set(settings, int(k));
    } else if (auto* x = std::get_if<StructuredField<S>>(&f.target)) {
      x->read(reader, f.key, settings, dimension);
    }
  }
}

/// Markdown table of the keys with units, ranges, defaults and meaning.
template <class S>
std::string describeFields(std::span<const FieldSpec<S>> table) {
  const S defaults{};
  std::string out = "| key | unit | range | default | meaning |\n|---|---|---|---|---|\n";
  for (const FieldSpec<S>& f : table) {
    std::string def, range = describe(f.range);
    if (auto* d = std::get_if<double S::*>(&f.target)) def = nlohmann::json(defaults.*(*d)).dump();
    else if (auto* i = std::get_if<int S::*>(&f.target)) def = std::to_string(defaults.*(*i));
    else if (auto* b = std::get_if<bool S::*>(&f.target)) def = defaults.*(*b) ? "true" : "false";
    else if (std::holds_alternative<std::optional<double> S::*>(f.target)) def = "none";
    else if (auto* t = std::get_if<std::string S::*>(&f.target)) {
      def = nlohmann::json(defaults.*(*t)).dump();
      range = "string";
    } else if (auto* v = std::get_if<VectorValue S::*>(&f.target)) {
      const VectorValue& d = defaults.*(*v);
      def = d == VectorValue{} ? "zero" : nlohmann::json(d).dump();
      range = "vector" + std::string(range == "any" ? "" : ", " + range);
    } else if (auto* c = std::get_if<ChoiceField<S>>(&f.target)) {
      def = "\"" + c->names[c->get(defaults)] + "\"";
      range.clear();
      for (const auto& n : c->names) range += (range.empty() ? "" : ", ") + n;
    } else if (auto* x = std::get_if<StructuredField<S>>(&f.target)) {
      def = "none";
      range = x->type;
    }
    if (f.resolvedDefault) def = f.resolvedDefault;
    if (f.required) def = "required";
    const bool choice = std::holds_alternative<ChoiceField<S>>(f.target);  // no unit column entry
    out += "| `" + std::string(f.key) + "` |" + (choice ? "" : " " + std::string(f.unit)) + " | " + range + " | " +
           def + " | " + f.doc + " |\n";
  }
  return out;
}

/// Limits of what a settings file may hold: deeper nesting or a larger file is refused before it
/// can exhaust the stack (nlohmann's copy, compare and dump recurse) or the memory.
inline constexpr int kMaxJsonDepth = 64;
inline constexpr std::size_t kMaxJsonBytes = std::size_t(64) << 20;

/// Parses JSON text strictly: syntax errors, nesting deeper than kMaxJsonDepth and a key repeated
/// within one object are SettingsErrors naming `origin` (the file) and, where known, the line or key.
nlohmann::json parseJsonText(const std::string& text, const std::string& origin);
/// Reads and parses a JSON file (parseJsonText), refusing files over kMaxJsonBytes.
nlohmann::json readJsonFile(const std::string& file);
/// Whether a string is valid UTF-8 (JSON text must be; nlohmann refuses to write anything else).
bool isUtf8(const std::string& text);

}  // namespace molten
