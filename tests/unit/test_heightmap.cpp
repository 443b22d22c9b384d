// Terrain height maps: ESRI ASCII grids and 16-bit PNGs against the bilinear surface of their
// samples, the heightfield collider's distance and normal, and bad files naming themselves.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <filesystem>
#include <fstream>
#include <random>

#include <png.h>

#include "core/collider.h"
#include "core/height_grid.h"
#include "scene/heightmap.h"

namespace molten {
namespace {

const std::filesystem::path kTmp = std::filesystem::temp_directory_path() / "molten_test_heightmap";

std::string writeFile(const std::string& name, const std::string& text) {
  std::filesystem::create_directories(kTmp);
  const std::string path = (kTmp / name).string();
  std::ofstream(path) << text;
  return path;
}

/// A 4 x 3 grid; rows are written north first, as ESRI does.
const double kRows[3][4] = {{7, 8, 9, 12}, {4, 5, 6, 2}, {1, 2, 3, 0.5}};  // north .. south

std::string ascText(const std::string& registration) {
  std::string s = "ncols 4\nnrows 3\n" + registration + "cellsize 2\nNODATA_value -9999\n";
  for (const auto& row : kRows) s += std::to_string(row[0]) + " " + std::to_string(row[1]) + " " +
                                     std::to_string(row[2]) + " " + std::to_string(row[3]) + "\n";
  return s;
}

/// The bilinear surface of the samples, written out independently of HeightGrid.
double bilinear(double x, double y, double x0, double y0, double cell) {
  const double u = (x - x0) / cell, v = (y - y0) / cell;
  const int i = std::min(int(u), 2), j = std::min(int(v), 1);
  const double fx = u - i, fy = v - j;
  auto node = [](int a, int b) { return kRows[2 - b][a]; };  // b = 0 is the south row
  return node(i, j) * (1 - fx) * (1 - fy) + node(i + 1, j) * fx * (1 - fy) + node(i, j + 1) * (1 - fx) * fy +
         node(i + 1, j + 1) * fx * fy;
}

// Must-show 2: height look-ups match the bilinear surface of the DEM.
TEST(Heightmap, AsciiGridLookupsMatchTheBilinearSurface) {
  const Result<HeightGrid> g = loadHeightmap(writeFile("dem.asc", ascText("xllcorner 10\nyllcorner 20\n")), {});
  ASSERT_TRUE(g.ok()) << g.error().message;
  const double x0 = 11.0, y0 = 21.0;  // corner registration: first node half a cell in
  EXPECT_EQ(g->x0(), x0);
  EXPECT_EQ(g->height(x0, y0), 1.0);          // south-west node is the last row's first value
  EXPECT_EQ(g->height(x0 + 6.0, y0 + 4.0), 12.0);  // north-east node
  std::mt19937 rng(1);
  std::uniform_real_distribution<double> ux(x0, x0 + 6.0), uy(y0, y0 + 4.0);
  double worst = 0.0, worstSlope = 0.0;
  for (int n = 0; n < 5000; ++n) {
    const double x = ux(rng), y = uy(rng), e = 1e-6;
    worst = std::max(worst, std::abs(g->height(x, y) - bilinear(x, y, x0, y0, 2.0)));
    const double fx = (bilinear(std::min(x + e, x0 + 6), y, x0, y0, 2) - bilinear(std::max(x - e, x0), y, x0, y0, 2)) /
                      (std::min(x + e, x0 + 6) - std::max(x - e, x0));
    worstSlope = std::max(worstSlope, std::abs(g->slope(x, y)[0] - fx));
  }
  EXPECT_LT(worst, 1e-12);
  EXPECT_LT(worstSlope, 1e-5);
  // Options: centre registration, vertical scale and offset.
  HeightmapOptions o;
  o.verticalScale = 0.5;
  o.z0 = -1.0;
  const Result<HeightGrid> c = loadHeightmap(writeFile("dem_c.asc", ascText("xllcenter 0\nyllcenter 0\n")), o);
  ASSERT_TRUE(c.ok()) << c.error().message;
  EXPECT_DOUBLE_EQ(c->height(3.0, 1.0), -1.0 + 0.5 * bilinear(3.0, 1.0, 0.0, 0.0, 2.0));
}

TEST(Heightmap, HeightfieldColliderDistanceAndNormalOnASlope) {
  // z = 0.3 x - 0.1 y sampled on a grid: bilinear is exact, so the distance is the plane's.
  std::vector<double> h;
  for (int j = 0; j < 5; ++j)
    for (int i = 0; i < 6; ++i) h.push_back(0.3 * i * 0.5 - 0.1 * j * 0.5);
  Collider<3> ground;
  ground.shape = ColliderShape::Heightfield;
  ground.terrain = std::make_shared<HeightGrid>(6, 5, 0.0, 0.0, 0.5, h);
  const Vec3 n = Vec3{{-0.3, 0.1, 1.0}} / std::sqrt(1.1);
  const Vec3 x{{1.2, 0.7, 2.0}};
  EXPECT_NEAR(ground.distance(x), dot(x, n), 1e-12);
  const Vec3 g = ground.outwardNormal(x);
  for (int k = 0; k < 3; ++k) EXPECT_NEAR(g[k], n[k], 1e-12);
}

void writeGrayPng(const std::string& path, int w, int h, int depth, int colour, const std::vector<unsigned>& v) {
  std::FILE* fp = std::fopen(path.c_str(), "wb");
  png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, nullptr, nullptr, nullptr);
  png_infop info = png_create_info_struct(png);
  png_init_io(png, fp);
  png_set_IHDR(png, info, w, h, depth, colour, PNG_INTERLACE_NONE, PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
  png_write_info(png, info);
  const int channels = colour == PNG_COLOR_TYPE_RGB ? 3 : 1;
  std::vector<unsigned char> row(std::size_t(w * channels * depth / 8));
  for (int j = 0; j < h; ++j) {
    for (int i = 0; i < w * channels; ++i) {
      const unsigned value = v[std::size_t(j * w + i / channels)];
      if (depth == 16) { row[2 * i] = (value >> 8) & 255; row[2 * i + 1] = value & 255; }
      else row[i] = value & 255;
    }
    png_write_row(png, row.data());
  }
  png_write_end(png, nullptr);
  png_destroy_write_struct(&png, &info);
  std::fclose(fp);
}

TEST(Heightmap, ANanCoordinateReadsANodeNotAnIndexFromNan) {
  // A diverged particle (NaN) meets the terrain once before the step reports it (ASan checks the
  // reads): the lookup takes the first cell, and is exact again for the next finite point.
  const HeightGrid g(3, 2, 0.0, 0.0, 1.0, {0.0, 1.0, 2.0, 3.0, 4.0, 5.0});
  const double nan = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(g.height(nan, 0.0), 0.0);
  EXPECT_EQ(g.height(1.0, nan), 1.0);
  EXPECT_EQ(g.slope(nan, nan)[0], 0.0);  // "outside" along both axes
  EXPECT_DOUBLE_EQ(g.height(1.5, 0.5), 0.5 * (1.0 + 2.0) * 0.5 + 0.5 * (4.0 + 5.0) * 0.5);
}

TEST(Heightmap, SixteenBitPngIsScaledAndFlippedToNorthUp) {
  const std::string path = (kTmp / "dem16.png").string();
  std::filesystem::create_directories(kTmp);
  writeGrayPng(path, 3, 2, 16, PNG_COLOR_TYPE_GRAY, {0, 65535, 1000, 300, 40000, 65535});  // top row first
  HeightmapOptions o;
  o.cellSize = 10.0;
  o.verticalScale = 100.0;  // metres for the full 16-bit range
  const Result<HeightGrid> g = loadHeightmap(path, o);
  ASSERT_TRUE(g.ok()) << g.error().message;
  EXPECT_DOUBLE_EQ(g->node(0, 1), 0.0);                      // top-left pixel is the north-west node
  EXPECT_DOUBLE_EQ(g->node(1, 1), 100.0);
  EXPECT_DOUBLE_EQ(g->node(1, 0), 100.0 * 40000.0 / 65535.0);  // bottom row is the south row
  EXPECT_DOUBLE_EQ(g->height(5.0, 5.0), 0.25 * (0.0 + 100.0 + 100.0 * 300.0 / 65535.0 + 100.0 * 40000.0 / 65535.0));
  HeightmapOptions noCell;
  noCell.verticalScale = 1.0;
  const Result<HeightGrid> bad = loadHeightmap(path, noCell);
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.error().message.find(path + ": a PNG height map needs cell_size"), std::string::npos);
}

// Must-show 3 (DEMs): missing, malformed and degenerate files give errors naming the file.
TEST(Heightmap, BadFilesGiveErrorsNamingTheFileAndLine) {
  struct Case {
    std::string name, text, needle;
  };
  const std::string head = "ncols 3\nnrows 2\nxllcorner 0\nyllcorner 0\ncellsize 1\n";
  const std::vector<Case> cases = {
      {"word.asc", head + "1 2 3\n4 five 6\n", "word.asc:7: 'five' is not a number"},
      {"short.asc", head + "1 2 3\n4 5\n", "5 height values, expected ncols x nrows = 6"},
      {"long.asc", head + "1 2 3\n4 5 6 7\n", "long.asc:7: more than ncols x nrows = 6 values"},
      {"nodata.asc", head + "NODATA_value -9999\n1 2 3\n4 -9999 6\n", "nodata.asc:8: NODATA cell (row 1, column 1)"},
      {"thin.asc", "ncols 1\nnrows 5\nxllcorner 0\nyllcorner 0\ncellsize 1\n1\n2\n3\n4\n5\n", "degenerate grid"},
      {"cell.asc", "ncols 2\nnrows 2\nxllcorner 0\nyllcorner 0\ncellsize 0\n1 2\n3 4\n", "cellsize must be > 0"},
      {"nohead.asc", "ncols 2\nnrows 2\ncellsize 1\n1 2\n3 4\n", "lacks xllcorner/xllcenter"},
      {"badhead.asc", "ncols two\n", "badhead.asc:1: header line 'ncols' needs a numeric value"},
      {"dem.tif", "II*", "unknown height map format '.tif'"},
      {"fake.png", "not a png", "fake.png: not a PNG file"},
      {"nanfirst.asc", head + "nan 2 3\n4 5 6\n", "nanfirst.asc:6: 'nan' is not a finite height (row 0, column 0)"},
      {"inf.asc", head + "1 2 3\n4 inf 6\n", "inf.asc:7: 'inf' is not a finite height (row 1, column 1)"},
      {"huge.asc", "ncols 100000\nnrows 100000\nxllcorner 0\nyllcorner 0\ncellsize 1\n1 2\n",
       "100000 x 100000 samples exceed the height map limit of 67108864"},
  };
  HeightmapOptions o;
  o.cellSize = 1.0;
  o.verticalScale = 1.0;
  for (const Case& c : cases) {
    const std::string file = writeFile(c.name, c.text);
    const Result<HeightGrid> g = loadHeightmap(file, o);
    ASSERT_FALSE(g.ok()) << c.name;
    EXPECT_NE(g.error().message.find(file), std::string::npos) << g.error().message;
    EXPECT_NE(g.error().message.find(c.needle), std::string::npos) << g.error().message;
  }
  const std::string rgb = (kTmp / "rgb.png").string();
  writeGrayPng(rgb, 2, 2, 8, PNG_COLOR_TYPE_RGB, {1, 2, 3, 4});
  const Result<HeightGrid> colour = loadHeightmap(rgb, o);
  ASSERT_FALSE(colour.ok());
  EXPECT_NE(colour.error().message.find(rgb + ": height map PNG must be 8- or 16-bit greyscale"), std::string::npos);
  const std::string cut = (kTmp / "cut.png").string();
  writeGrayPng(cut, 64, 64, 16, PNG_COLOR_TYPE_GRAY, std::vector<unsigned>(64 * 64, 7));
  std::filesystem::resize_file(cut, std::filesystem::file_size(cut) / 2);
  const Result<HeightGrid> truncated = loadHeightmap(cut, o);
  ASSERT_FALSE(truncated.ok());
  EXPECT_NE(truncated.error().message.find(cut + ": corrupt or truncated PNG"), std::string::npos) << truncated.error().message;
  const Result<HeightGrid> missing = loadHeightmap((kTmp / "gone.asc").string(), o);
  ASSERT_FALSE(missing.ok());
  EXPECT_NE(missing.error().message.find("gone.asc: height map file not found"), std::string::npos);
}

// A 100-byte PNG declaring 1e6 x 1e6 pixels is refused from its header, before any allocation.
TEST(Heightmap, PngHeaderBeyondTheLimitIsRefusedBeforeDecoding) {
  std::filesystem::create_directories(kTmp);
  const std::string path = (kTmp / "bomb.png").string();
  std::FILE* fp = std::fopen(path.c_str(), "wb");
  png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, nullptr, nullptr, nullptr);
  png_infop info = png_create_info_struct(png);
  png_init_io(png, fp);
  png_set_IHDR(png, info, 1000000, 1000000, 16, PNG_COLOR_TYPE_GRAY, PNG_INTERLACE_NONE, PNG_COMPRESSION_TYPE_DEFAULT,
               PNG_FILTER_TYPE_DEFAULT);
  png_write_info(png, info);
  const unsigned char junk[16] = {};
  png_write_chunk(png, reinterpret_cast<png_const_bytep>("IDAT"), junk, sizeof junk);  // the reader stops here
  png_destroy_write_struct(&png, &info);
  std::fclose(fp);
  ASSERT_LT(std::filesystem::file_size(path), 100u);
  HeightmapOptions o;
  o.cellSize = 1.0;
  o.verticalScale = 1.0;
  const Result<HeightGrid> g = loadHeightmap(path, o);
  ASSERT_FALSE(g.ok());
  EXPECT_NE(g.error().message.find(path + ": 1000000 x 1000000 pixels exceed the height map limit of 67108864 samples"),
            std::string::npos) << g.error().message;
}

}  // namespace
}  // namespace molten
