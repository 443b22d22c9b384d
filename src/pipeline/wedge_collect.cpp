// `molten wedge collect`: summary.csv from the variants' manifests and, on a heightfield scene, the
// inundation probability per DEM node: the fraction of complete variants whose lava lies on the
// ground at that node in the last frame (the volcanologist's hazard map).
#include <algorithm>
#include <cmath>
#include <filesystem>

#include <fmt/format.h>
#include <fmt/ranges.h>

#include "io/atomic_file.h"
#include "io/strict_json.h"
#include "pipeline/cache_frames.h"
#include "pipeline/wedge.h"
#include "render/colormap.h"
#include "render/image.h"
#include "scene/scene.h"

namespace molten {
namespace fs = std::filesystem;

namespace {

/// Lava lies on the ground at a node when a particle is this many particle spacings or less above
/// the DEM there: particles still falling from a vent do not count.
constexpr double kGroundSpacings = 3.0;

std::string csvField(const std::string& s) {
  if (s.find_first_of(",\"\n") == std::string::npos) return s;
  std::string out = "\"";
  for (char c : s) out += c == '"' ? std::string("\"\"") : std::string(1, c);
  return out + "\"";
}

std::string figure(const nlohmann::json& m, const std::string& column) {
  const nlohmann::json& frames = m.contains("frames") && m["frames"].is_array() ? m["frames"] : nlohmann::json::array();
  const nlohmann::json last = frames.empty() ? nlohmann::json::object() : frames.back();
  auto number = [](const nlohmann::json& j, const char* key) {
    return j.contains(key) && j[key].is_number() ? fmt::format("{:.6g}", j[key].get<double>()) : std::string();
  };
  if (column == "status") return m.value("status", std::string("missing"));
  if (column == "frames") return std::to_string(m.value("frames_written", 0));
  if (column == "particles") return last.contains("particles") ? last["particles"].dump() : "";
  if (column == "front_m") return number(last, "front_m");
  if (column == "solid_fraction") return number(last, "solid_fraction");
  if (column == "emitted_volume_m3") return number(m, "emitted_volume_m3");
  if (column == "shortfall") return m.value("emission_shortfall", std::string());
  if (column == "wall_s") return m.contains("timings") ? number(m["timings"], "wall_s") : "";
  double steps = 0.0;  // step_s: the frames' own stepping times, which add up across a resumed run's parts
  for (const auto& f : frames) steps += f.value("wall_s", 0.0);
  return frames.empty() ? "" : fmt::format("{:.3f}", steps);
}

nlohmann::json manifestOf(const Variant& v) {
  try {
    return readJsonFile((fs::path(v.directory) / "manifest.json").string());
  } catch (const std::exception&) {
    return nlohmann::json::object();
  }
}

Result<const HeightGrid*> inundationGrid(const Wedge& w, const Scene& scene) {
  for (const ColliderDesc& c : scene.colliders) {
    if (w.inundation && c.name != *w.inundation) continue;
    if (c.terrain) return c.terrain.get();
    if (w.inundation)
      return Error{fmt::format("{}: summary.inundation: collider \"{}\" is not a heightfield", w.file, c.name)};
  }
  if (w.inundation && !w.inundation->empty())
    return Error{fmt::format("{}: summary.inundation: the scene has no collider \"{}\"", w.file, *w.inundation)};
  return static_cast<const HeightGrid*>(nullptr);
}

/// Marks the nodes a variant's last frame covers; an Error if the frame cannot be read.
Status cover(const Variant& v, const nlohmann::json& m, const HeightGrid& grid, std::vector<unsigned char>& covered) {
  const int last = m.value("frames_written", 0);
  const std::string format = m.value("format", std::string("ply"));
  auto frame = readCacheFrame((fs::path(v.directory) / cacheFrameFileName(last, format)).string());
  if (!frame) return frame.error();
  const PlyColumn *x = frame->column("x"), *y = frame->column("y"), *z = frame->column("z");
  if (!x || !y || !z) return Error{fmt::format("{}: frame {} lacks x, y or z", v.directory, last)};
  const double spacing = m.contains("scene") && m["scene"].is_object() ? m["scene"].value("particle_spacing", 0.05) : 0.05;
  for (std::size_t k = 0; k < frame->count; ++k) {
    const double px = x->values[k], py = y->values[k];
    const int i = int(std::lround((px - grid.x0()) / grid.cell())), j = int(std::lround((py - grid.y0()) / grid.cell()));
    if (i < 0 || j < 0 || i >= grid.nx() || j >= grid.ny()) continue;
    if (z->values[k] - grid.height(px, py) > kGroundSpacings * spacing) continue;
    covered[std::size_t(j) * std::size_t(grid.nx()) + std::size_t(i)] = 1;
  }
  return okStatus();
}

std::string asciiGrid(const HeightGrid& g, const std::vector<double>& p) {
  std::string out = fmt::format("ncols {}\nnrows {}\nxllcenter {}\nyllcenter {}\ncellsize {}\nNODATA_value -9999\n",
                                g.nx(), g.ny(), g.x0(), g.y0(), g.cell());
  for (int j = g.ny() - 1; j >= 0; --j) {  // ESRI order: the northern row first
    for (int i = 0; i < g.nx(); ++i)
      out += fmt::format("{}{:.4g}", i ? " " : "", p[std::size_t(j) * std::size_t(g.nx()) + std::size_t(i)]);
    out += "\n";
  }
  return out;
}

/// Hill-shaded terrain (light from the north-west, 45 degrees up) with the probability over it,
/// yellow where few variants reach to red where all do; north is up.
Image hazardImage(const HeightGrid& g, const std::vector<double>& p) {
  const int scale = std::clamp(640 / std::max(g.nx(), g.ny()), 1, 8);
  Image image{g.nx() * scale, g.ny() * scale, {}};
  image.rgb.resize(std::size_t(image.width) * std::size_t(image.height) * 3);
  const double light[3] = {-0.5, 0.5, std::sqrt(0.5)};
  for (int py = 0; py < image.height; ++py) {
    for (int px = 0; px < image.width; ++px) {
      const int i = px / scale, j = g.ny() - 1 - py / scale;
      const double dx = (g.node(std::min(i + 1, g.nx() - 1), j) - g.node(std::max(i - 1, 0), j)) / (2 * g.cell());
      const double dy = (g.node(i, std::min(j + 1, g.ny() - 1)) - g.node(i, std::max(j - 1, 0))) / (2 * g.cell());
      const double shade = std::max(0.0, (-dx * light[0] - dy * light[1] + light[2]) / std::sqrt(dx * dx + dy * dy + 1));
      double rgb[3] = {0.05 + 0.6 * shade, 0.05 + 0.6 * shade, 0.05 + 0.6 * shade};
      const double q = p[std::size_t(j) * std::size_t(g.nx()) + std::size_t(i)];
      if (q > 0) {
        const double lava[3] = {1.0, 0.9 * (1.0 - q) + 0.02, 0.02}, alpha = 0.45 + 0.5 * q;
        for (int c = 0; c < 3; ++c) rgb[c] = (1 - alpha) * rgb[c] + alpha * lava[c];
      }
      const std::size_t at = 3 * (std::size_t(py) * std::size_t(image.width) + std::size_t(px));
      for (int c = 0; c < 3; ++c) image.rgb[at + std::size_t(c)] = std::uint8_t(std::lround(255 * srgbFromLinear(rgb[c])));
    }
  }
  return image;
}

}  // namespace

Result<CollectResult> collectWedge(const Wedge& w, const std::vector<Variant>& variants) {
  auto scene = loadScene(w.scene, w.set);
  if (!scene) return scene.error();
  auto grid = inundationGrid(w, scene.value());
  if (!grid) return grid.error();
  const HeightGrid* g = grid.value();
  std::vector<unsigned char> covered;
  std::vector<double> probability(g ? std::size_t(g->nx()) * std::size_t(g->ny()) : 0, 0.0);
  CollectResult result;
  result.variants = int(variants.size());
  std::vector<std::string> header = {"variant", "directory"};
  for (const WedgeAxis& a : w.axes) header.push_back(csvField(a.key));
  header.insert(header.end(), w.columns.begin(), w.columns.end());
  std::string csv = fmt::format("{}\n", fmt::join(header, ","));
  for (const Variant& v : variants) {
    try {
      const nlohmann::json m = manifestOf(v);
      std::vector<std::string> row = {csvField(v.name), csvField(v.directory)};
      for (const std::string& o : v.overrides) row.push_back(csvField(o.substr(o.find('=') + 1)));
      for (const std::string& c : w.columns) row.push_back(csvField(figure(m, c)));
      csv += fmt::format("{}\n", fmt::join(row, ","));
      if (m.value("status", std::string()) != "complete") continue;
      ++result.complete;
      if (!g) continue;
      covered.assign(probability.size(), 0);
      if (Status s = cover(v, m, *g, covered); !s) return s.error();
      for (std::size_t k = 0; k < covered.size(); ++k) probability[k] += covered[k];
    } catch (const nlohmann::json::exception& e) {  // a manifest edited by hand, say
      return Error{fmt::format("{}/manifest.json: unexpected content ({})", v.directory, e.what())};
    }
  }
  result.summary = (fs::path(w.directory) / "summary.csv").string();
  std::error_code ec;
  fs::create_directories(w.directory, ec);
  if (Status s = writeFileAtomic(result.summary, csv); !s) return s.error();
  if (!g || result.complete == 0) return result;
  for (double& q : probability) q /= double(result.complete);
  result.maxProbability = *std::max_element(probability.begin(), probability.end());
  result.raster = (fs::path(w.directory) / "inundation.asc").string();
  result.image = (fs::path(w.directory) / "inundation.png").string();
  if (Status s = writeFileAtomic(result.raster, asciiGrid(*g, probability)); !s) return s.error();
  if (Status s = writePng(result.image, hazardImage(*g, probability)); !s) return s.error();
  return result;
}

}  // namespace molten
