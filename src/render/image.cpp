#include "render/image.h"

#include <csetjmp>

#include <fmt/format.h>
#include <png.h>

#include "io/atomic_file.h"

namespace molten {
namespace {

struct PngSink {
  std::string bytes;
  std::string error;
};

void appendBytes(png_structp png, png_bytep data, png_size_t size) {
  auto* sink = static_cast<PngSink*>(png_get_io_ptr(png));
  sink->bytes.append(reinterpret_cast<const char*>(data), size);
}

void flushNothing(png_structp) {}

void recordError(png_structp png, png_const_charp message) {
  static_cast<PngSink*>(png_get_error_ptr(png))->error = message;
  png_longjmp(png, 1);
}

/// libpng reports errors by longjmp: this frame holds no objects with destructors past setjmp.
bool encodeInto(const Image& image, PngSink& sink) {
  png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, &sink, recordError, nullptr);
  if (!png) return false;
  png_infop info = png_create_info_struct(png);
  if (!info || setjmp(png_jmpbuf(png))) {
    png_destroy_write_struct(&png, &info);
    return false;
  }
  png_set_write_fn(png, &sink, appendBytes, flushNothing);
  // Previews favour speed over size: zlib level 3 is several times faster than the default.
  png_set_compression_level(png, 3);
  png_set_IHDR(png, info, png_uint_32(image.width), png_uint_32(image.height), 8, PNG_COLOR_TYPE_RGB,
               PNG_INTERLACE_NONE, PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
  png_set_sRGB(png, info, PNG_sRGB_INTENT_PERCEPTUAL);
  png_write_info(png, info);
  for (int y = 0; y < image.height; ++y)
    png_write_row(png, image.rgb.data() + 3 * std::size_t(y) * std::size_t(image.width));
  png_write_end(png, info);
  png_destroy_write_struct(&png, &info);
  return true;
}

}  // namespace

Result<std::string> encodePng(const Image& image) {
  if (image.width <= 0 || image.height <= 0 ||
      image.rgb.size() != 3 * std::size_t(image.width) * std::size_t(image.height))
    return Error{fmt::format("PNG encoding: bad image size {}x{}", image.width, image.height)};
  PngSink sink;
  if (!encodeInto(image, sink)) return Error{fmt::format("PNG encoding failed ({})", sink.error)};
  return std::move(sink.bytes);
}

Status writePng(const std::string& path, const Image& image) {
  auto bytes = encodePng(image);
  if (!bytes) return Error{fmt::format("{}: {}", path, bytes.error().message)};
  return writeFileAtomic(path, bytes.value());
}

}  // namespace molten
