#include "io/strict_json.h"

#include <cmath>
#include <fstream>
#include <sstream>

#include <fmt/format.h>

namespace molten {

std::string Range::describe() const {
  std::string s;
  if (std::isfinite(lo)) s += (loOpen ? "> " : ">= ") + nlohmann::json(lo).dump();
  if (std::isfinite(hi)) s += (s.empty() ? "" : ", ") + std::string(hiOpen ? "< " : "<= ") + nlohmann::json(hi).dump();
  return s.empty() ? "any" : s;
}

ObjectReader::ObjectReader(const nlohmann::json& object, std::string file, std::string path)
    : json_(&object), file_(std::move(file)), path_(std::move(path)) {
  if (!object.is_object()) throw SettingsError(fmt::format("{}: {}: expected an object", file_, path_.empty() ? "(top level)" : path_));
}

std::string ObjectReader::keyPath(const std::string& key) const {
  return path_.empty() ? key : path_ + "." + key;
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
  if (!range.contains(v)) fail(key, fmt::format("must be {} (got {})", range.describe(), j.dump()));
  return v;
}

double ObjectReader::number(const std::string& key, double fallback, Range range) const {
  return has(key) ? number(key, range) : fallback;
}

int ObjectReader::integer(const std::string& key, Range range) const {
  const nlohmann::json& j = at(key);
  if (!j.is_number_integer()) fail(key, "expected an integer, got " + typeName(j) + " " + j.dump());
  const double v = j.get<double>();
  if (!range.contains(v) || std::abs(v) > 2e9) fail(key, fmt::format("must be {} (got {})", range.describe(), j.dump()));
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
  fail(key, fmt::format("unknown value \"{}\" (expected one of {})", v, all));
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

nlohmann::json readJsonFile(const std::string& file) {
  std::ifstream in(file, std::ios::binary);
  if (!in) throw SettingsError(fmt::format("{}: cannot open file for reading", file));
  std::stringstream buffer;
  buffer << in.rdbuf();
  const std::string text = buffer.str();
  try {
    return nlohmann::json::parse(text);
  } catch (const nlohmann::json::parse_error& e) {
    // Turn the byte offset into a line number for the message.
    const std::size_t at = std::min<std::size_t>(e.byte, text.size());
    const long line = 1 + std::count(text.begin(), text.begin() + long(at), '\n');
    throw SettingsError(fmt::format("{}:{}: invalid JSON ({})", file, line, e.what()));
  } catch (const nlohmann::json::exception& e) {  // e.g. a number that overflows a double
    throw SettingsError(fmt::format("{}: invalid JSON ({})", file, e.what()));
  }
}

}  // namespace molten
