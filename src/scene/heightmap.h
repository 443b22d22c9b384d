#pragma once
// Terrain height maps: ESRI ASCII grids (.asc, the common DEM exchange format) and 16-bit (or
// 8-bit) greyscale PNGs, turned into a HeightGrid with a cell size, origin and vertical scale.
// Errors are one line naming the file (and the line for .asc).
#include <optional>
#include <string>
#include <vector>

#include "core/height_grid.h"
#include "core/result.h"

namespace molten {

/// Raw samples of a raster, rows from south (j = 0) to north, as stored values.
struct Raster {
  int nx = 0, ny = 0;
  std::vector<double> values;              ///< values[j * nx + i]
  std::optional<double> cellSize;          ///< from the file (.asc)
  std::optional<double> x0, y0;            ///< position of node (0, 0) from the file (.asc)
  double fullScale = 1.0;                  ///< PNG: the largest storable value (65535 or 255)
};

struct HeightmapOptions {
  std::optional<double> cellSize;          ///< m; required for PNG, overrides the .asc cellsize
  std::optional<double> x0, y0;            ///< m; node (0, 0) position (PNG default 0, 0)
  double z0 = 0.0;                         ///< m, added to every height
  /// .asc: metres per stored unit (default 1). PNG: metres for the full range (value / fullScale).
  std::optional<double> verticalScale;
};

/// Samples a height map may hold (8192 x 8192); headers are checked against it before decoding.
inline constexpr std::size_t kMaxHeightmapSamples = std::size_t(8192) * 8192;

Result<Raster> readAsciiGrid(const std::string& file);
Result<Raster> readPngHeights(const std::string& file);
/// Loads by extension (.asc, .png) and builds the height grid.
Result<HeightGrid> loadHeightmap(const std::string& file, const HeightmapOptions& options);

}  // namespace molten
