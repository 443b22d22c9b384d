#include "render/preview_settings.h"

#include <fmt/format.h>
#include <fmt/ranges.h>

namespace molten {
namespace {

constexpr Range kPixels{16.0, 8192.0, false, false};
constexpr Range kFov{0.0, 180.0, true, true};

Vec3 toVec3(const std::array<double, 3>& a) { return Vec3{{a[0], a[1], a[2]}}; }

CameraSettings readCamera(const ObjectReader& r) {
  CameraSettings c;
  c.position = toVec3(r.vector("position", 3));
  c.lookAt = toVec3(r.vector("look_at", 3));
  c.up = toVec3(r.vector("up", 3, {0.0, 0.0, 1.0}));
  c.fovDegrees = r.number("fov", 40.0, kFov);
  r.finish();
  if (!validCamera(c))
    r.fail("position", "the camera needs position != look_at and an up vector not along the view direction");
  return c;
}

ValueRange readRange(const ObjectReader& r) {
  const auto v = r.vector("range", 2);
  if (!(v[1] > v[0])) r.fail("range", fmt::format("expected [min, max] with max > min, got [{}, {}]", v[0], v[1]));
  return {v[0], v[1]};
}

void checkEven(const ObjectReader& r, const PreviewSettings& s) {
  // H.264 in yuv420p stores colour per 2x2 block: the film needs even sizes.
  if (!s.film) return;
  if (s.width % 2 != 0) r.fail("width", fmt::format("must be even when film is on (got {})", s.width));
  if (s.height % 2 != 0) r.fail("height", fmt::format("must be even when film is on (got {})", s.height));
}

}  // namespace

const std::vector<FieldSpec<PreviewSettings>>& previewKeys() {
  using S = PreviewSettings;
  static const std::vector<FieldSpec<S>> table = {
      {"width", &S::width, "px", kPixels, "image width (even when film is on)"},
      {"height", &S::height, "px", kPixels, "image height (even when film is on)"},
      {"attribute",
       ChoiceField<S>{colorAttributeNames(), [](S& s, int v) { s.attribute = ColorAttribute(v); },
                      [](const S& s) { return int(s.attribute); }},
       "", kAny, "what the colour shows; thermal scenes: temperature (maps in docs/preview.md)"},
      {"radius", &S::radius, "m", kNonNegative, "particle draw radius; 0: half the scene's particle_spacing"},
      {"ground", &S::ground, "", kAny, "checkered ground plane at z = 0 (3D) where no collider is the floor"},
      {"film", &S::film, "", kAny, "encode preview.mp4 (H.264) at the end of a run; needs ffmpeg"},
  };
  return table;
}

Result<PreviewSettings> parsePreviewSettings(const nlohmann::json& preview, const std::string& file,
                                             const std::string& path, ColorAttribute attribute) {
  const nlohmann::json empty = nlohmann::json::object();
  try {
    const ObjectReader r(preview.is_null() ? empty : preview, file, path);
    PreviewSettings s;
    s.attribute = attribute;
    readFields(r, s, std::span<const FieldSpec<PreviewSettings>>(previewKeys()));
    if (r.has("range")) s.range = readRange(r);
    if (r.has("camera")) s.camera = readCamera(r.object("camera"));
    r.finish();
    checkEven(r, s);
    return s;
  } catch (const SettingsError& e) {
    return Error{e.what()};
  }
}

Result<PreviewSettings> applyOverrides(PreviewSettings s, const PreviewOverrides& o) {
  if (o.attribute) {
    const auto a = colorAttributeFromName(*o.attribute);
    if (!a) return Error{fmt::format("unknown attribute \"{}\" (expected one of {})", *o.attribute,
                                     fmt::join(colorAttributeNames(), ", "))};
    s.attribute = *a;
  }
  const auto checkPixels = [](const char* what, int v) -> Status {
    if (!kPixels.contains(v)) return Error{fmt::format("--{} must be {} (got {})", what, describe(kPixels), v)};
    return okStatus();
  };
  if (o.width) {
    if (Status st = checkPixels("width", *o.width); !st) return st.error();
    s.width = *o.width;
  }
  if (o.height) {
    if (Status st = checkPixels("height", *o.height); !st) return st.error();
    s.height = *o.height;
  }
  return s;
}

std::string previewKeyReference() {
  std::string out = describeFields(std::span<const FieldSpec<PreviewSettings>>(previewKeys()));
  out += "| `range` | attribute units | [min, max], max > min | physical (run), the cache's (render) | "
         "colour-map range for the whole film |\n";
  out += "| `camera.position` | m | 3 numbers | framed on the particles | eye position (3D only) |\n";
  out += "| `camera.look_at` | m | 3 numbers | | point at the image centre |\n";
  out += "| `camera.up` | | 3 numbers, not along the view | [0, 0, 1] | world direction shown upwards |\n";
  out += "| `camera.fov` | degrees | > 0, < 180 | 40 | vertical field of view |\n";
  return out;
}

}  // namespace molten
