#pragma once
// An 8-bit sRGB image and its PNG encoding (libpng, written atomically).
#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "core/result.h"

namespace molten {

struct Image {
  int width = 0, height = 0;
  std::vector<std::uint8_t> rgb;  ///< sRGB-encoded, row-major from the top, 3 bytes per pixel

  std::array<std::uint8_t, 3> pixel(int x, int y) const {
    const std::size_t k = 3 * (std::size_t(y) * std::size_t(width) + std::size_t(x));
    return {rgb[k], rgb[k + 1], rgb[k + 2]};
  }
};

Result<std::string> encodePng(const Image& image);
/// Encodes in memory, then writes through a temporary file and rename.
Status writePng(const std::string& path, const Image& image);

}  // namespace molten
