#include "scene/heightmap.h"

#include <cctype>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

#include <fmt/format.h>

namespace molten {
namespace {

std::string lower(std::string s) {
  for (char& ch : s) ch = char(std::tolower(static_cast<unsigned char>(ch)));
  return s;
}

/// Whether the whole token reads as a number (finite or not: "nan" is data, not a header key).
bool readsAsNumber(const std::string& token, double& out) {
  char* end = nullptr;
  out = std::strtod(token.c_str(), &end);
  return !token.empty() && *end == '\0';
}

bool parseNumber(const std::string& token, double& out) { return readsAsNumber(token, out) && std::isfinite(out); }

/// The .asc header: "key value" lines before the first line that starts with a number.
Status readAscHeader(std::istream& in, const std::string& file, std::map<std::string, double>& header,
                     std::string& firstDataLine, int& line) {
  std::string text;
  while (std::getline(in, text)) {
    ++line;
    std::istringstream f(text);
    std::string key, value;
    if (!(f >> key)) continue;
    double number = 0.0;
    if (readsAsNumber(key, number)) {
      firstDataLine = text;
      return okStatus();
    }
    if (!(f >> value) || !parseNumber(value, number))
      return Error{fmt::format("{}:{}: header line '{}' needs a numeric value", file, line, key)};
    header[lower(key)] = number;
  }
  return Error{fmt::format("{}: no height values after the header", file)};
}

Status checkAscHeader(const std::map<std::string, double>& h, const std::string& file) {
  for (const char* key : {"ncols", "nrows", "cellsize"})
    if (!h.count(key)) return Error{fmt::format("{}: ESRI ASCII grid header lacks '{}'", file, key)};
  if (!(h.count("xllcorner") || h.count("xllcenter")) || !(h.count("yllcorner") || h.count("yllcenter")))
    return Error{fmt::format("{}: ESRI ASCII grid header lacks xllcorner/xllcenter or yllcorner/yllcenter", file)};
  if (h.at("ncols") < 2 || h.at("nrows") < 2 || h.at("ncols") != std::floor(h.at("ncols")) ||
      h.at("nrows") != std::floor(h.at("nrows")))
    return Error{fmt::format("{}: degenerate grid: ncols and nrows must be whole numbers >= 2", file)};
  if (h.at("ncols") * h.at("nrows") > double(kMaxHeightmapSamples))
    return Error{fmt::format("{}: {} x {} samples exceed the height map limit of {} (resample the DEM)", file,
                             h.at("ncols"), h.at("nrows"), kMaxHeightmapSamples)};
  if (!(h.at("cellsize") > 0.0)) return Error{fmt::format("{}: degenerate grid: cellsize must be > 0", file)};
  return okStatus();
}

/// Values row by row from the north (ESRI order) into rows from the south.
Status readAscValues(std::istream& in, const std::string& file, const std::map<std::string, double>& h,
                     std::string text, int line, Raster& r) {
  const std::size_t total = std::size_t(r.nx) * std::size_t(r.ny);
  const bool hasNodata = h.count("nodata_value") > 0;
  const double nodata = hasNodata ? h.at("nodata_value") : 0.0;
  r.values.assign(total, 0.0);
  std::size_t n = 0;
  do {
    std::istringstream f(text);
    std::string token;
    while (f >> token) {
      double v = 0.0;
      if (!readsAsNumber(token, v)) return Error{fmt::format("{}:{}: '{}' is not a number", file, line, token)};
      if (!std::isfinite(v))
        return Error{fmt::format("{}:{}: '{}' is not a finite height (row {}, column {})", file, line, token,
                                 n / std::size_t(r.nx), n % std::size_t(r.nx))};
      if (n == total) return Error{fmt::format("{}:{}: more than ncols x nrows = {} values", file, line, total)};
      const std::size_t row = n / std::size_t(r.nx), col = n % std::size_t(r.nx);
      if (hasNodata && v == nodata)
        return Error{fmt::format("{}:{}: NODATA cell (row {}, column {}): fill the gaps before use", file, line, row, col)};
      r.values[(std::size_t(r.ny) - 1 - row) * std::size_t(r.nx) + col] = v;
      ++n;
    }
    ++line;
  } while (std::getline(in, text));
  if (n < total) return Error{fmt::format("{}: {} height values, expected ncols x nrows = {}", file, n, total)};
  return okStatus();
}

}  // namespace

Result<Raster> readAsciiGrid(const std::string& file) {
  std::ifstream in(file);
  if (!in) return Error{fmt::format("{}: cannot open height map", file)};
  std::map<std::string, double> h;
  std::string first;
  int line = 0;
  if (Status s = readAscHeader(in, file, h, first, line); !s) return s.error();
  if (Status s = checkAscHeader(h, file); !s) return s.error();
  Raster r;
  r.nx = int(h.at("ncols"));
  r.ny = int(h.at("nrows"));
  r.cellSize = h.at("cellsize");
  // Cell-corner registration puts the first sample half a cell in from the corner.
  const double half = 0.5 * *r.cellSize;
  r.x0 = h.count("xllcenter") ? h.at("xllcenter") : h.at("xllcorner") + half;
  r.y0 = h.count("yllcenter") ? h.at("yllcenter") : h.at("yllcorner") + half;
  if (Status s = readAscValues(in, file, h, first, line, r); !s) return s.error();
  return r;
}

Result<HeightGrid> loadHeightmap(const std::string& file, const HeightmapOptions& o) {
  std::error_code ec;  // a name the file system refuses (too long, say) is an error here, not a throw
  if (!std::filesystem::exists(file, ec))
    return Error{fmt::format("{}: height map file not found{}", file, ec ? " (" + ec.message() + ")" : "")};
  const std::string ext = lower(std::filesystem::path(file).extension().string());
  const bool png = ext == ".png";
  if (!png && ext != ".asc")
    return Error{fmt::format("{}: unknown height map format '{}' (use .asc or .png)", file, ext)};
  Result<Raster> raster = png ? readPngHeights(file) : readAsciiGrid(file);
  if (!raster) return raster.error();
  const std::optional<double> cell = o.cellSize ? o.cellSize : raster->cellSize;
  if (!cell) return Error{fmt::format("{}: a PNG height map needs cell_size", file)};
  if (png && !o.verticalScale) return Error{fmt::format("{}: a PNG height map needs vertical_scale", file)};
  const double scale = o.verticalScale.value_or(1.0) / raster->fullScale;
  std::vector<double> heights(raster->values.size());
  for (std::size_t k = 0; k < heights.size(); ++k) heights[k] = o.z0 + scale * raster->values[k];
  const double x0 = o.x0 ? *o.x0 : raster->x0.value_or(0.0);
  const double y0 = o.y0 ? *o.y0 : raster->y0.value_or(0.0);
  return HeightGrid(raster->nx, raster->ny, x0, y0, *cell, std::move(heights));
}

}  // namespace molten
