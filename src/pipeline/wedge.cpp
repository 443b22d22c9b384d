#include "pipeline/wedge.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdint>
#include <filesystem>

#include <fmt/format.h>
#include <fmt/ranges.h>

#include "io/strict_json.h"
#include "pipeline/run.h"
#include "scene/scene.h"

namespace molten {
namespace fs = std::filesystem;

std::vector<std::string> Variant::sets() const {
  std::vector<std::string> all = wedgeSet;
  all.insert(all.end(), overrides.begin(), overrides.end());
  return all;
}

namespace {

/// Six significant digits: sampled values print short in names and plans, and read back exactly.
double rounded(double v) { return std::stod(fmt::format("{:.6g}", v)); }

/// splitmix64 (Steele, Lea, Flood 2014): the same samples from a seed on every platform and
/// standard library, which std::uniform_real_distribution does not promise.
struct SplitMix {
  std::uint64_t state;
  double next() {
    std::uint64_t z = (state += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    z ^= z >> 31;
    return double(z >> 11) * 0x1.0p-53;
  }
};

std::vector<double> numbers(const ObjectReader& r, const std::string& key) {
  const nlohmann::json& j = r.json().at(key);
  if (j.is_number()) return {r.number(key)};
  if (!j.is_array() || j.empty()) r.fail(key, "expected a number or a non-empty array of numbers");
  return {};  // arrays: the caller reads them with vector()
}

std::vector<nlohmann::json> rangeValues(const ObjectReader& r) {
  const double from = r.number("from"), to = r.number("to");
  const int count = r.integer("count", Range{1, 1e6});
  const std::string spacing = r.choice("spacing", {"linear", "log"}, "linear");
  if (spacing == "log" && (from <= 0 || to <= 0)) r.fail("from", "a log range needs from and to > 0");
  r.finish();
  std::vector<nlohmann::json> out;
  for (int k = 0; k < count; ++k) {
    const double t = count == 1 ? 0.0 : double(k) / double(count - 1);
    const double v = spacing == "log" ? from * std::pow(to / from, t) : from + (to - from) * t;
    out.push_back(rounded(v));
  }
  return out;
}

std::vector<nlohmann::json> randomValues(const ObjectReader& r) {
  const int count = r.integer("count", Range{1, 1e6});
  const unsigned seed = unsigned(r.integer("seed", 1, Range{0, 2147483647}));
  std::vector<double> lo = numbers(r, "min"), hi = numbers(r, "max");
  if (lo.empty() != hi.empty()) r.fail("max", "min and max must both be numbers or both arrays");
  const bool vector = lo.empty();
  if (vector) {
    const int size = int(r.json().at("min").size());
    if (size > 3 || int(r.json().at("max").size()) != size) r.fail("max", "min and max need the same length (<= 3)");
    const auto a = r.vector("min", size), b = r.vector("max", size);
    lo.assign(a.begin(), a.begin() + size);
    hi.assign(b.begin(), b.begin() + size);
  }
  for (std::size_t c = 0; c < lo.size(); ++c)
    if (hi[c] < lo[c]) r.fail("max", "must be >= min in every component");
  r.finish();
  SplitMix rng{seed};
  std::vector<nlohmann::json> out;
  for (int k = 0; k < count; ++k) {
    nlohmann::json sample = nlohmann::json::array();
    for (std::size_t c = 0; c < lo.size(); ++c) sample.push_back(rounded(lo[c] + (hi[c] - lo[c]) * rng.next()));
    out.push_back(vector ? sample : sample[0]);
  }
  return out;
}

WedgeAxis readAxis(const nlohmann::json& j, const std::string& file, const std::string& path) {
  // "values" holds JSON of any type, which ObjectReader has no reader for: it is taken out here.
  nlohmann::json rest = j;
  const bool listed = rest.contains("values");
  const nlohmann::json values = listed ? rest["values"] : nlohmann::json();
  if (listed) rest.erase("values");
  ObjectReader r(rest, file, path);
  WedgeAxis axis;
  axis.key = r.string("key");
  if (axis.key.empty() || axis.key.find('=') != std::string::npos)
    r.fail("key", "expected a scene key path such as \"model.radius\"");
  const int given = int(listed) + int(r.has("range")) + int(r.has("random"));
  if (given != 1) r.fail("values", "give exactly one of values, range or random");
  if (listed) {
    if (!values.is_array()) throw SettingsError(fmt::format("{}: {}.values: expected an array", file, path));
    if (values.empty()) throw SettingsError(fmt::format("{}: {}.values: the axis is empty", file, path));
    for (std::size_t k = 0; k < values.size(); ++k)
      if (values[k].is_null() || values[k].is_object())
        throw SettingsError(fmt::format("{}: {}.values[{}]: expected a number, string, boolean or array", file, path, k));
    axis.values.assign(values.begin(), values.end());
  } else if (r.has("range")) {
    axis.values = rangeValues(r.object("range"));
  } else {
    axis.values = randomValues(r.object("random"));
  }
  r.finish();
  return axis;
}

void readSummary(const ObjectReader& r, Wedge& w) {
  w.columns = kSummaryColumns;
  if (r.has("columns")) {
    w.columns = r.strings("columns");
    for (std::size_t k = 0; k < w.columns.size(); ++k)
      if (std::find(kSummaryColumns.begin(), kSummaryColumns.end(), w.columns[k]) == kSummaryColumns.end())
        r.fail(fmt::format("columns[{}]", k), fmt::format("unknown figure \"{}\" (one of particles, front_m, "
                                                          "solid_fraction, emitted_volume_m3, shortfall, frames, wall_s, step_s, status)",
                                                          w.columns[k]));
  }
  if (r.has("inundation")) w.inundation = r.string("inundation");
  r.finish();
}

void readSlurm(const ObjectReader& r, SlurmSettings& s) {
  s.partition = r.string("partition", "");
  s.cpusPerTask = r.integer("cpus_per_task", 1, Range{1, 4096});
  s.time = r.string("time", s.time);
  r.finish();
}

Wedge readWedge(const nlohmann::json& root, const std::string& file) {
  if (!root.is_object()) throw SettingsError(fmt::format("{}: expected a JSON object", file));
  if (!root.contains("scene") && root.contains("time") && root.contains("model"))
    throw SettingsError(fmt::format("{}: a scene file (it has \"time\" and \"model\"), not a wedge: run it with "
                                    "`molten run {}`; a wedge names its scene under \"scene\" (docs/wedges.md)",
                                    file, file));
  ObjectReader r(root, file, "");
  Wedge w;
  w.file = file;
  w.name = r.string("name", fs::path(file).stem().string());
  const fs::path scene(r.string("scene"));
  w.scene = (scene.is_absolute() ? scene : (fs::path(file).parent_path() / scene)).lexically_normal().string();
  if (r.has("set")) w.set = r.strings("set");
  const std::vector<ObjectReader> axes = r.objects("axes");
  if (axes.empty()) r.fail("axes", "a wedge needs at least one axis");
  for (const ObjectReader& a : axes) w.axes.push_back(readAxis(a.json(), file, a.path()));
  w.zip = r.choice("combine", {"product", "zip"}, "product") == "zip";
  if (w.zip)
    for (std::size_t k = 1; k < w.axes.size(); ++k)
      if (w.axes[k].values.size() != w.axes[0].values.size())
        r.fail("combine", fmt::format("zip needs axes of one length: axes[0] has {} values, axes[{}] has {}",
                                      w.axes[0].values.size(), k, w.axes[k].values.size()));
  w.directory = r.string("directory");
  if (w.directory.empty()) r.fail("directory", "must not be empty");
  w.threads = r.integer("threads", 1, Range{1, 4096});
  if (r.has("frames")) w.frames = r.integer("frames", Range{1, 1e9});
  static const nlohmann::json kNone = nlohmann::json::object();
  readSummary(r.has("summary") ? r.object("summary") : ObjectReader(kNone, file, "summary"), w);
  if (r.has("slurm")) readSlurm(r.object("slurm"), w.slurm);
  r.finish();
  std::size_t count = w.zip ? w.axes[0].values.size() : 1;
  if (!w.zip)
    for (const WedgeAxis& a : w.axes) count *= a.values.size();
  if (count > 100000) r.fail("axes", fmt::format("{} variants (more than 100000)", count));
  return w;
}

/// A value as it reads in a directory name: numbers and words as they are, arrays joined by '_'.
std::string nameOf(const nlohmann::json& v) {
  if (v.is_string()) return v.get<std::string>();
  if (!v.is_array()) return v.dump();
  std::string s;
  for (const auto& e : v) s += (s.empty() ? "" : "_") + nameOf(e);
  return s;
}

std::string variantName(int index, const Wedge& w, const std::vector<nlohmann::json>& values) {
  std::string name = fmt::format("{:03d}", index);
  for (std::size_t a = 0; a < values.size(); ++a) {
    const std::string& key = w.axes[a].key;
    name += fmt::format("_{}={}", key.substr(key.rfind('.') == std::string::npos ? 0 : key.rfind('.') + 1),
                        nameOf(values[a]));
  }
  for (char& c : name)
    if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '.' || c == '=' || c == '-' || c == '_')) c = '_';
  return name.size() > 96 ? name.substr(0, 96) : name;  // the index keeps shortened names unique
}

/// Whether the key path names something in the scene's JSON (an absent optional key does not).
bool pathExists(const nlohmann::json& root, const std::string& path) {
  const nlohmann::json* node = &root;
  std::size_t start = 0;
  while (true) {
    const auto dot = path.find('.', start);
    const std::string key = path.substr(start, dot == std::string::npos ? std::string::npos : dot - start);
    if (node->is_array()) {
      if (key.empty() || key.find_first_not_of("0123456789") != std::string::npos || key.size() > 9) return false;
      if (std::stoul(key) >= node->size()) return false;
      node = &(*node)[std::stoul(key)];
    } else if (node->is_object() && node->contains(key)) {
      node = &(*node)[key];
    } else {
      return false;
    }
    if (dot == std::string::npos) return true;
    start = dot + 1;
  }
}

/// Why a variant's existing cache is not this variant's ("" when it is, or there is none): a cache
/// of another scene would be skipped as complete, or refuse to resume, so it is named up front.
std::string staleCache(const Variant& v, const nlohmann::json& scene) {
  const fs::path manifest = fs::path(v.directory) / "manifest.json";
  std::error_code ec;
  if (!fs::exists(manifest, ec)) return "";
  try {
    if (readJsonFile(manifest.string()).value("scene", nlohmann::json()) == scene) return "";
  } catch (const std::exception&) {
    return fmt::format("{}: unreadable; remove it to run the variant afresh", manifest.string());
  }
  return fmt::format("{} holds a cache of a different scene (the wedge or the scene changed since it ran); remove it, "
                     "or give the wedge another directory", v.directory);
}

}  // namespace

Result<Wedge> loadWedge(const std::string& file) {
  try {
    return readWedge(readJsonFile(file), file);
  } catch (const SettingsError& e) {
    return Error{e.what()};
  }
}

std::vector<Variant> wedgeVariants(const Wedge& w) {
  std::vector<Variant> out;
  const std::size_t n = w.axes.size();
  std::vector<std::size_t> at(n, 0);
  const std::size_t count = w.zip ? w.axes[0].values.size() : 0;
  for (int index = 0;; ++index) {
    if (w.zip && std::size_t(index) == count) break;
    std::vector<nlohmann::json> values;
    Variant v;
    v.index = index;
    v.wedgeSet = w.set;
    for (std::size_t a = 0; a < n; ++a) {
      values.push_back(w.axes[a].values[w.zip ? std::size_t(index) : at[a]]);
      v.overrides.push_back(w.axes[a].key + "=" + values.back().dump());
    }
    v.name = variantName(index, w, values);
    v.directory = (fs::path(w.directory) / v.name).string();
    out.push_back(std::move(v));
    if (w.zip) continue;
    std::size_t a = n;  // odometer: the last axis turns fastest
    while (a > 0 && ++at[a - 1] == w.axes[a - 1].values.size()) at[--a] = 0;
    if (a == 0) break;
  }
  return out;
}

Status validateWedge(const Wedge& w, const std::vector<Variant>& variants) {
  nlohmann::json base;
  try {
    base = readJsonFile(w.scene);
  } catch (const SettingsError& e) {
    return Error{fmt::format("{}: scene: {}", w.file, e.what())};
  }
  std::string problems;
  for (const std::string& s : w.set)
    if (Status st = applyOverride(base, s); !st) problems += fmt::format("{}: set: {}\n", w.file, st.error().message);
  if (!problems.empty()) return Error{problems.substr(0, problems.size() - 1)};
  // A key the scene lacks is named once, at its axis, rather than once per variant.
  for (std::size_t a = 0; a < w.axes.size(); ++a) {
    if (pathExists(base, w.axes[a].key)) continue;
    std::vector<std::string> sets = w.set;
    sets.push_back(w.axes[a].key + "=" + w.axes[a].values[0].dump());
    auto scene = loadScene(w.scene, sets);
    // Only a refusal of the key itself; a value the key takes badly is the variants' error below.
    const bool keyRefused = !scene && (scene.error().message.find("unknown key") != std::string::npos ||
                                       scene.error().message.find("--set ") != std::string::npos);
    if (keyRefused)
      problems += fmt::format("{}: axes[{}].key: \"{}\" is not a key the scene takes ({})\n", w.file, a, w.axes[a].key,
                              scene.error().message);
  }
  if (!problems.empty()) return Error{problems.substr(0, problems.size() - 1)};
  RunOptions check;
  check.frames = w.frames;
  for (const Variant& v : variants) {
    auto scene = loadScene(w.scene, v.sets());
    std::string why;
    if (!scene) why = scene.error().message;
    else if (auto run = checkRun(scene.value(), check); !run) why = run.error().message;
    else why = staleCache(v, scene->source);
    if (!why.empty()) problems += fmt::format("{}: variant {} ({}): {}\n", w.file, v.name, fmt::join(v.overrides, " "), why);
  }
  if (!problems.empty()) return Error{problems.substr(0, problems.size() - 1)};
  return okStatus();
}

VariantState variantState(const Variant& v) {
  VariantState s;
  const fs::path manifest = fs::path(v.directory) / "manifest.json";
  std::error_code ec;
  if (!fs::exists(manifest, ec)) return s;
  try {
    const nlohmann::json m = readJsonFile(manifest.string());
    s.status = m.value("status", std::string("running"));
    s.framesWritten = m.value("frames_written", 0);
    s.framesPlanned = m.value("frames_planned", 0);
  } catch (const std::exception&) {
    s.status = "unreadable";
  }
  s.resumable = fs::exists(fs::path(v.directory) / "checkpoint.bin", ec) && s.framesWritten > 0;
  return s;
}

VariantStart variantStart(const VariantState& s) {
  if (s.status == "missing") return VariantStart::Fresh;
  return s.resumable ? VariantStart::Resume : VariantStart::Overwrite;
}

std::vector<std::string> variantCommand(const Wedge& w, const Variant& v, const std::string& molten, int threads,
                                        VariantStart start) {
  std::vector<std::string> argv = {molten, "run", w.scene, "-o", v.directory, "--threads", std::to_string(threads)};
  if (w.frames) argv.insert(argv.end(), {"--frames", std::to_string(*w.frames)});
  for (const std::string& s : v.sets()) argv.insert(argv.end(), {"--set", s});
  if (start == VariantStart::Resume) argv.push_back("--resume");
  if (start == VariantStart::Overwrite) argv.push_back("--overwrite");
  return argv;
}

std::string describePlan(const Wedge& w, const std::vector<Variant>& variants) {
  std::string out = fmt::format("wedge {}: {} variants of {} ({} of {} axes){}\n", w.name, variants.size(), w.scene,
                                w.zip ? "zip" : "product", w.axes.size(),
                                w.set.empty() ? "" : fmt::format(", every variant with --set {}", fmt::join(w.set, " --set ")));
  for (const Variant& v : variants) {
    const VariantState s = variantState(v);
    const std::string state = s.status == "missing" ? "not run" : fmt::format("{} {}/{}", s.status, s.framesWritten, s.framesPlanned);
    out += fmt::format("  {}  {}  [{}]\n", v.directory, fmt::join(v.overrides, " "), state);
  }
  return out;
}

}  // namespace molten
