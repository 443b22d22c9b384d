#include "io/strict_json.h"

#include <cmath>
#include <algorithm>

#include <fmt/format.h>

#include "io/atomic_file.h"

namespace molten {

std::string describe(const Range& r) {
  std::string s;
  if (std::isfinite(r.lo)) s += (r.loOpen ? "> " : ">= ") + nlohmann::json(r.lo).dump();
  if (std::isfinite(r.hi)) s += (s.empty() ? "" : ", ") + std::string(r.hiOpen ? "< " : "<= ") + nlohmann::json(r.hi).dump();
  return s.empty() ? "any" : s;
}

ObjectReader::ObjectReader(const nlohmann::json& object, std::string file, std::string path)
    : json_(&object), file_(std::move(file)), path_(std::move(path)) {
  if (!object.is_object()) throw SettingsError(fmt::format("{}: {}: expected an object", file_, path_.empty() ? "(top level)" : path_));
}

namespace {

/// A key or value as a message may show it: one line, control characters escaped as JSON writes them.
std::string printable(const std::string& text) {
  if (std::none_of(text.begin(), text.end(), [](char c) { return static_cast<unsigned char>(c) < 0x20; }))
    return text;
  const std::string quoted = nlohmann::json(text).dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
  return quoted.substr(1, quoted.size() - 2);
}

}  // namespace

std::string ObjectReader::keyPath(const std::string& key) const {
  return path_.empty() ? printable(key) : path_ + "." + printable(key);
}

void ObjectReader::fail(const std::string& key, const std::string& problem) const {
  throw SettingsError(fmt::format("{}: {}: {}", file_, keyPath(key), problem));
}

bool ObjectReader::has(const std::string& key) const { return json_->contains(key); }

const nlohmann::json& ObjectReader::at(const std::string& key) const {
  auto it = json_->find(key);
  if (it == json_->end()) fail(key, "missing required key");
  used_.insert(key);
  return *it;
}

static std::string typeName(const nlohmann::json& j) { return j.type_name(); }

double ObjectReader::number(const std::string& key, Range range) const {
  const nlohmann::json& j = at(key);
  if (!j.is_number()) fail(key, "expected a number, got " + typeName(j) + " " + j.dump());
  const double v = j.get<double>();
  if (!std::isfinite(v)) fail(key, "must be finite");
  if (!range.contains(v)) fail(key, fmt::format("must be {} (got {})", describe(range), j.dump()));
  return v;
}

double ObjectReader::number(const std::string& key, double fallback, Range range) const {
  return has(key) ? number(key, range) : fallback;
}

int ObjectReader::integer(const std::string& key, Range range) const {
  const nlohmann::json& j = at(key);
  if (!j.is_number_integer()) fail(key, "expected an integer, got " + typeName(j) + " " + j.dump());
  const double v = j.get<double>();
  if (!range.contains(v) || std::abs(v) > 2e9) fail(key, fmt::format("must be {} (got {})", describe(range), j.dump()));
  return j.get<int>();
}

int ObjectReader::integer(const std::string& key, int fallback, Range range) const {
  return has(key) ? integer(key, range) : fallback;
}

bool ObjectReader::boolean(const std::string& key, bool fallback) const {
  if (!has(key)) return fallback;
  const nlohmann::json& j = at(key);
  if (!j.is_boolean()) fail(key, "expected true or false, got " + typeName(j) + " " + j.dump());
  return j.get<bool>();
}

std::string ObjectReader::string(const std::string& key) const {
  const nlohmann::json& j = at(key);
  if (!j.is_string()) fail(key, "expected a string, got " + typeName(j) + " " + j.dump());
  return j.get<std::string>();
}

std::string ObjectReader::string(const std::string& key, const std::string& fallback) const {
  return has(key) ? string(key) : fallback;
}

std::string ObjectReader::choice(const std::string& key, const std::vector<std::string>& names) const {
  const std::string v = string(key);
  std::string all;
  for (const std::string& n : names) {
    if (n == v) return v;
    all += (all.empty() ? "" : ", ") + ("\"" + n + "\"");
  }
  fail(key, fmt::format("unknown value \"{}\" (expected one of {})", printable(v), all));
}

std::string ObjectReader::choice(const std::string& key, const std::vector<std::string>& names,
                                 const std::string& fallback) const {
  return has(key) ? choice(key, names) : fallback;
}

std::array<double, 3> ObjectReader::vector(const std::string& key, int size) const {
  const nlohmann::json& j = at(key);
  if (!j.is_array() || int(j.size()) != size)
    fail(key, fmt::format("expected an array of {} numbers, got {}", size, j.dump()));
  std::array<double, 3> v{0.0, 0.0, 0.0};
  for (int k = 0; k < size; ++k) {
    if (!j[k].is_number()) fail(key, fmt::format("entry {} is not a number ({})", k, j[k].dump()));
    v[k] = j[k].get<double>();
    if (!std::isfinite(v[k])) fail(key, fmt::format("entry {} must be finite", k));
  }
  return v;
}

std::array<double, 3> ObjectReader::vector(const std::string& key, int size,
                                           std::array<double, 3> fallback) const {
  return has(key) ? vector(key, size) : fallback;
}

void normaliseVector(const ObjectReader& reader, const std::string& key, VectorValue& v, int dimension) {
  double len = 0.0;
  for (int k = 0; k < dimension; ++k) len += v[k] * v[k];
  len = std::sqrt(len);
  if (len < 1e-12) reader.fail(key, "must not be the zero vector");
  for (double& c : v) c /= len;
}

ObjectReader ObjectReader::object(const std::string& key) const {
  const nlohmann::json& j = at(key);
  if (!j.is_object()) fail(key, "expected an object, got " + typeName(j));
  return ObjectReader(j, file_, keyPath(key));
}

std::vector<ObjectReader> ObjectReader::objects(const std::string& key) const {
  const nlohmann::json& j = at(key);
  if (!j.is_array()) fail(key, "expected an array of objects, got " + typeName(j));
  std::vector<ObjectReader> out;
  for (std::size_t k = 0; k < j.size(); ++k) {
    const std::string path = fmt::format("{}[{}]", keyPath(key), k);
    if (!j[k].is_object()) throw SettingsError(fmt::format("{}: {}: expected an object", file_, path));
    out.emplace_back(j[k], file_, path);
  }
  return out;
}

std::vector<std::string> ObjectReader::strings(const std::string& key) const {
  const nlohmann::json& j = at(key);
  if (!j.is_array()) fail(key, "expected an array of strings");
  std::vector<std::string> out;
  for (const auto& e : j) {
    if (!e.is_string()) fail(key, "expected an array of strings, got entry " + e.dump());
    out.push_back(e.get<std::string>());
  }
  return out;
}

void ObjectReader::finish() const {
  for (auto it = json_->begin(); it != json_->end(); ++it)
    if (!used_.count(it.key()) && !(it.key().size() > 0 && it.key()[0] == '_'))
      fail(it.key(), "unknown key");
}

namespace {

/// Where the parser is: one level per open object or array, for depth and duplicate-key checks
/// and to name the key path in messages.
struct JsonLevel {
  bool object = false;
  std::set<std::string> keys;
  std::string key;   ///< the object's current key
  long index = -1;   ///< the array's current entry
};

std::string levelPath(const std::vector<JsonLevel>& levels) {
  std::string path;
  for (const JsonLevel& l : levels) {
    if (l.object && !l.key.empty()) path += (path.empty() ? "" : ".") + printable(l.key);
    else if (!l.object && l.index >= 0) path += fmt::format("[{}]", l.index);
  }
  return path;
}

}  // namespace

bool isUtf8(const std::string& text) {
  try {
    (void)nlohmann::json(text).dump();
    return true;
  } catch (const nlohmann::json::type_error&) {
    return false;
  }
}

nlohmann::json parseJsonText(const std::string& text, const std::string& origin) {
  using Event = nlohmann::json::parse_event_t;
  std::vector<JsonLevel> levels;
  const auto check = [&](int depth, Event event, nlohmann::json& parsed) {
    const bool opens = event == Event::object_start || event == Event::array_start;
    if ((opens || event == Event::value) && !levels.empty() && !levels.back().object) ++levels.back().index;
    if (opens) {
      if (depth >= kMaxJsonDepth) {
        std::string path = levelPath(levels);
        if (path.size() > 60) path = path.substr(0, 60) + "...";
        throw SettingsError(fmt::format("{}: {}: nested deeper than {} levels", origin, path, kMaxJsonDepth));
      }
      levels.push_back(JsonLevel{event == Event::object_start, {}, {}, -1});
    } else if (event == Event::object_end || event == Event::array_end) {
      if (!levels.empty()) levels.pop_back();
    } else if (event == Event::key && !levels.empty()) {
      JsonLevel& top = levels.back();
      top.key = parsed.get<std::string>();
      if (!top.keys.insert(top.key).second)
        throw SettingsError(fmt::format("{}: {}: duplicate key (an object must not repeat a key)", origin,
                                        levelPath(levels)));
    }
    return true;
  };
  try {
    return nlohmann::json::parse(text, check);
  } catch (const nlohmann::json::parse_error& e) {
    // Turn the byte offset into a line number for the message.
    const std::size_t at = std::min<std::size_t>(e.byte, text.size());
    const long line = 1 + std::count(text.begin(), text.begin() + long(at), '\n');
    throw JsonSyntaxError(fmt::format("{}:{}: invalid JSON ({})", origin, line, e.what()));
  } catch (const nlohmann::json::exception& e) {  // e.g. a number that overflows a double
    throw JsonSyntaxError(fmt::format("{}: invalid JSON ({})", origin, e.what()));
  }
}

nlohmann::json readJsonFile(const std::string& file) {
  auto text = readFileBytes(file, kMaxJsonBytes);
  if (!text) throw SettingsError(text.error().message);
  return parseJsonText(*text, file);
}

}  // namespace molten
