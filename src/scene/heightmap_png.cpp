// 16-bit / 8-bit greyscale PNG height maps through libpng (errors return, never abort).
#include <csetjmp>
#include <cstdio>
#include <memory>
#include <vector>

#include <fmt/format.h>
#include <png.h>

#include "scene/heightmap.h"

namespace molten {
namespace {

struct PngReader {
  png_structp png = nullptr;
  png_infop info = nullptr;
  std::FILE* fp = nullptr;
  ~PngReader() {
    png_destroy_read_struct(&png, info ? &info : nullptr, nullptr);
    if (fp) std::fclose(fp);
  }
};

void warn(png_structp, png_const_charp) {}
[[noreturn]] void fail(png_structp png, png_const_charp) { png_longjmp(png, 1); }  // quiet: we report

/// Everything written after setjmp lives behind a pointer set before it: a longjmp then leaves
/// no modified automatic object with an indeterminate value.
struct PngBuffers {
  Raster out;
  std::vector<png_bytep> rows;
  std::vector<unsigned char> data;
};

}  // namespace

Result<Raster> readPngHeights(const std::string& file) {
  PngReader r;
  r.fp = std::fopen(file.c_str(), "rb");
  if (!r.fp) return Error{fmt::format("{}: cannot open height map", file)};
  unsigned char sig[8] = {};
  if (std::fread(sig, 1, 8, r.fp) != 8 || png_sig_cmp(sig, 0, 8)) return Error{fmt::format("{}: not a PNG file", file)};
  r.png = png_create_read_struct(PNG_LIBPNG_VER_STRING, nullptr, fail, warn);
  r.info = r.png ? png_create_info_struct(r.png) : nullptr;
  if (!r.info) return Error{fmt::format("{}: cannot start the PNG reader", file)};
  const auto buffers = std::make_unique<PngBuffers>();
  Raster& out = buffers->out;
  std::vector<png_bytep>& rows = buffers->rows;
  std::vector<unsigned char>& data = buffers->data;
  if (setjmp(png_jmpbuf(r.png))) return Error{fmt::format("{}: corrupt or truncated PNG", file)};
  png_init_io(r.png, r.fp);
  png_set_sig_bytes(r.png, 8);
  png_read_info(r.png, r.info);
  const int depth = png_get_bit_depth(r.png, r.info), colour = png_get_color_type(r.png, r.info);
  if (colour != PNG_COLOR_TYPE_GRAY || (depth != 16 && depth != 8))
    return Error{fmt::format("{}: height map PNG must be 8- or 16-bit greyscale (no colour, no alpha)", file)};
  const double width = png_get_image_width(r.png, r.info), height = png_get_image_height(r.png, r.info);
  if (width * height > double(kMaxHeightmapSamples))
    return Error{fmt::format("{}: {} x {} pixels exceed the height map limit of {} samples (resample the DEM)", file,
                             width, height, kMaxHeightmapSamples)};
  out.nx = int(width);
  out.ny = int(height);
  if (out.nx < 2 || out.ny < 2) return Error{fmt::format("{}: degenerate height map: fewer than 2x2 pixels", file)};
  const std::size_t bytes = depth / 8, stride = bytes * std::size_t(out.nx);
  data.resize(stride * std::size_t(out.ny));
  rows.resize(std::size_t(out.ny));
  for (int j = 0; j < out.ny; ++j) rows[std::size_t(j)] = data.data() + stride * std::size_t(j);
  png_read_image(r.png, rows.data());
  out.fullScale = depth == 16 ? 65535.0 : 255.0;
  out.values.resize(std::size_t(out.nx) * std::size_t(out.ny));
  for (int j = 0; j < out.ny; ++j)  // image rows run north to south; grid rows from the south
    for (int i = 0; i < out.nx; ++i) {
      const unsigned char* p = rows[std::size_t(j)] + bytes * std::size_t(i);
      const double v = depth == 16 ? double((p[0] << 8) | p[1]) : double(p[0]);  // PNG is big-endian
      out.values[std::size_t(out.ny - 1 - j) * std::size_t(out.nx) + std::size_t(i)] = v;
    }
  return std::move(out);
}

}  // namespace molten
