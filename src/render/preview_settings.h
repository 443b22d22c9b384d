#pragma once
// Settings of the preview renderer: the scene's `output.preview` object, or `molten render`'s
// command-line options on top of it. Parsed strictly: unknown keys, wrong types and
// out-of-range values are errors naming the file and the key path.
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "core/result.h"
#include "io/strict_json.h"
#include "render/camera.h"
#include "render/colormap.h"

namespace molten {

struct PreviewSettings {
  int width = 640;                             ///< pixels, [16, 8192]; even when film is on
  int height = 360;                            ///< pixels, [16, 8192]; even when film is on
  ColorAttribute attribute = ColorAttribute::Age;
  std::optional<ValueRange> range;             ///< attribute units; omitted: the film's (docs/preview.md)
  double radius = 0.0;                         ///< m, >= 0; 0: half the scene's particle_spacing
  std::optional<CameraSettings> camera;        ///< 3D only; omitted: framed on the particles
  bool ground = true;                          ///< the z = 0 plane with a checker (3D only)
  bool film = true;                            ///< encode <dir>/preview.mp4 at the end of a run
};

/// Key table of the scalar keys (range and camera are read by hand: they are not scalars).
const std::vector<FieldSpec<PreviewSettings>>& previewKeys();

/// Parses `preview` (an object; null means all defaults). `path` is its key path in `file`.
/// Without an "attribute" key the map is `attribute` (temperature for thermal scenes).
Result<PreviewSettings> parsePreviewSettings(const nlohmann::json& preview, const std::string& file,
                                             const std::string& path = "output.preview",
                                             ColorAttribute attribute = ColorAttribute::Age);

/// `molten render` options: each one given replaces the setting.
struct PreviewOverrides {
  std::optional<std::string> attribute;  ///< "age", "temperature" or "speed"
  std::optional<int> width, height;      ///< pixels
};

Result<PreviewSettings> applyOverrides(PreviewSettings settings, const PreviewOverrides& overrides);

/// Markdown reference of the preview keys (for docs/preview.md).
std::string previewKeyReference();

}  // namespace molten
