#include "scene/scene.h"

#include <algorithm>
#include <cmath>

#include <fmt/format.h>

#include "io/strict_json.h"
#include "scene/budget.h"
#include "scene/collider_keys.h"
#include "scene/emitter_keys.h"
#include "scene/model_keys.h"
#include "scene/output_keys.h"
#include "scene/seed_field_keys.h"
#include "scene/sph_keys.h"
#include "scene/thermal_keys.h"

namespace molten {
namespace {
/// The scene-file names of the model types, in the order of ModelSettings' alternatives.
constexpr const char* kModelNames[] = {"clavet", "seed_field", "sph"};
static_assert(std::size(kModelNames) == std::variant_size_v<ModelSettings>);

void parseTime(const ObjectReader& r, TimeSettings& t) {
  t.fps = r.number("fps", t.fps, kPositive);
  t.frames = r.integer("frames", Range{1, 1e7});
  t.substeps = r.integer("substeps", t.substeps, Range{1, 100000});
  r.finish();
}

/// A kernel reaching more than kMaxRadiusSpacings lattice spacings has thousands of neighbours per
/// particle (and the rest-density sum over its lattice alone would not finish).
constexpr double kMaxRadiusSpacings = 8.0;
void checkRadiusReach(const ObjectReader& r, double radius, double spacing) {
  if (radius > kMaxRadiusSpacings * spacing)
    r.fail("radius", fmt::format("the interaction radius {} m is more than {} particle spacings ({} m): reduce "
                                 "the radius or coarsen particle_spacing", radius, kMaxRadiusSpacings, spacing));
}

void parseModel(const ObjectReader& r, Scene& scene) {
  const std::string type = r.choice("type", {kModelNames, kModelNames + std::variant_size_v<ModelSettings>});
  if (type == "clavet") {
    ClavetSettings s;
    readClavetModel(r, scene.dimension, scene.particleSpacing, s);
    scene.model = s;
  } else if (type == "seed_field") {
    SeedFieldSettings s;
    readSeedFieldModel(r, scene.time, scene.particleSpacing, s);
    scene.model = s;
  } else {
    SphSettings s;
    readSphModel(r, scene.dimension, scene.particleSpacing, scene.density, scene.thermal.has_value(), s);
    scene.model = s;
  }
  checkRadiusReach(r, interactionRadius(scene.model), scene.particleSpacing);
  r.finish();
}

void parseOutput(const ObjectReader& r, OutputSettings& o) {
  o.directory = r.string("directory");
  if (o.directory.empty()) r.fail("directory", "must not be empty");
  o.format = r.choice("format", {"ply", "vdb"}, "ply");  // "vdb": VDB points (docs/meshing.md)
  readFields<OutputSettings>(r, o, outputKeys());
  if (r.has("preview")) {
    o.previewJson = r.object("preview").json();
    o.preview = true;
  }
  r.finish();
}

}  // namespace

std::string_view modelName(const ModelSettings& model) { return kModelNames[model.index()]; }

double interactionRadius(const ModelSettings& model) {
  if (const auto* seed = std::get_if<SeedFieldSettings>(&model)) return 2.0 * seed->radius;
  return std::visit([](const auto& s) { return s.radius; }, model);
}

Status applyOverride(nlohmann::json& root, const std::string& assignment) {
  const auto eq = assignment.find('=');
  if (eq == std::string::npos || eq == 0)
    return Error{fmt::format("--set {}: expected key.path=value", assignment)};
  if (!isUtf8(assignment)) return Error{"--set: the assignment is not valid UTF-8"};
  const std::string path = assignment.substr(0, eq), text = assignment.substr(eq + 1);
  // Each key of the path is a level of the scene: a path deeper than the nesting files may have
  // would build a document whose recursive checks overflow the stack.
  if (std::size_t(std::count(path.begin(), path.end(), '.')) >= std::size_t(kMaxJsonDepth))
    return Error{fmt::format("--set {}...: the key path is nested deeper than {} levels", path.substr(0, 60),
                             kMaxJsonDepth)};
  nlohmann::json value;
  try {
    value = parseJsonText(text, "--set " + path);
  } catch (const JsonSyntaxError&) {
    value = text;  // a bare word (or an unparseable number) is a string
  } catch (const SettingsError& e) {  // JSON the limits refuse (too deep, a repeated key)
    return Error{e.what()};
  }
  nlohmann::json* node = &root;
  std::size_t start = 0;
  while (true) {
    const auto dot = path.find('.', start);
    const std::string key = path.substr(start, dot == std::string::npos ? std::string::npos : dot - start);
    if (key.empty()) return Error{fmt::format("--set {}: empty key in path", assignment)};
    nlohmann::json* child = nullptr;
    if (node->is_array()) {  // an index into a list: colliders.0.friction
      const std::string list = start == 0 ? std::string("the scene") : path.substr(0, start - 1);
      const bool digits = key.find_first_not_of("0123456789") == std::string::npos && key.size() < 10;
      if (!digits)
        return Error{fmt::format("--set {}: '{}' is a list: expected an index, not '{}'", assignment, list, key)};
      const std::size_t index = std::stoul(key);
      if (index >= node->size())
        return Error{fmt::format("--set {}: index {} is out of range ('{}' has {} entries)", assignment, index, list,
                                 node->size())};
      child = &(*node)[index];
    } else if (node->is_object()) {
      child = &(*node)[key];
    } else {
      return Error{fmt::format("--set {}: '{}' is not inside an object or a list", assignment, key)};
    }
    if (dot == std::string::npos) {
      *child = value;
      return okStatus();
    }
    node = child;
    if (node->is_null()) *node = nlohmann::json::object();
    start = dot + 1;
  }
}

Result<Scene> parseScene(const nlohmann::json& root, const std::string& file) {
  if (root.is_object() && root.contains("scene") && root.contains("axes") && !root.contains("time"))
    return Error{fmt::format("{}: a wedge file (it has \"scene\" and \"axes\"), not a scene: check it with "
                             "`molten wedge validate {}` and run it with `molten wedge run {}`",
                             file, file, file)};
  try {
    Scene scene;
    scene.file = file;
    scene.source = root;
    const ObjectReader r(root, file, "");
    scene.name = r.string("name", "scene");
    scene.dimension = r.integer("dimension", 3, Range{2, 3});
    parseTime(r.object("time"), scene.time);
    const int dim = scene.dimension;
    scene.gravity = r.vector("gravity", dim, dim == 2 ? Vec3d{0.0, -9.81, 0.0} : Vec3d{0.0, 0.0, -9.81});
    scene.particleSpacing = r.number("particle_spacing", kPositive);
    scene.density = r.number("density", scene.density, kPositive);
    if (r.has("thermal")) {  // thermal: particle masses (and SPH's rest density) follow the material's density
      scene.thermal = readThermal(r.object("thermal"), r.object("model").string("type", "clavet"));
      if (!r.has("density")) scene.density = scene.thermal->material.density;
      else if (scene.density != scene.thermal->material.density)
        r.fail("density", fmt::format("{} differs from thermal.material.density ({}); omit one",
                                      scene.density, scene.thermal->material.density));
    }
    parseModel(r.object("model"), scene);
    for (const ObjectReader& e : r.objects("emitters")) scene.emitters.push_back(parseEmitter(e, scene, scene.emitters.size()));
    if (scene.emitters.empty()) r.fail("emitters", "at least one emitter is needed");
    if (r.has("colliders"))
      for (const ObjectReader& c : r.objects("colliders")) scene.colliders.push_back(parseCollider(c, dim, scene.colliders.size(), scene.thermal.has_value()));
    checkVentSurfaces(scene);  // vents sitting on a collider
    if (r.has("domain")) {
      const ObjectReader d = r.object("domain");
      DomainDesc box{d.vector("min", dim), d.vector("max", dim)};
      for (int k = 0; k < dim; ++k)
        if (!(box.max[k] > box.min[k])) d.fail("max", fmt::format("must exceed min on axis {}", k));
      d.finish();
      scene.domain = box;
    }
    parseOutput(r.object("output"), scene.output);
    if (r.has("max_particles")) scene.maxParticles = r.number("max_particles", Range{1.0, 1e12});
    r.finish();
    if (Status s = checkParticleBudget(scene, scene.time.frames); !s) return s.error();
    return scene;
  } catch (const SettingsError& e) {
    return Error{e.what()};
  } catch (const nlohmann::json::exception& e) {
    return Error{fmt::format("{}: {}", file, e.what())};
  }
}

Result<Scene> loadScene(const std::string& file, const std::vector<std::string>& overrides) {
  if (!isUtf8(file))  // the cache manifest records the scene's file name, and JSON holds only UTF-8
    return Error{fmt::format("{}: the scene file's name is not valid UTF-8; rename it", file)};
  nlohmann::json root;
  try {
    root = readJsonFile(file);
  } catch (const SettingsError& e) {
    return Error{e.what()};
  }
  for (const std::string& o : overrides)
    if (Status s = applyOverride(root, o); !s) return Error{fmt::format("{}: {}", file, s.error().message)};
  return parseScene(root, file);
}

std::string sceneKeyReference() {
  return "## model (type \"clavet\")\n\n" + describeFields<ClavetSettings>(clavetKeys()) +
         "\n## model (type \"seed_field\")\n\n" + describeFields<SeedFieldSettings>(seedFieldKeys()) +
         "\n## model (type \"sph\")\n\n" + describeFields<SphSettings>(sphKeys()) +
         "\n" + thermalKeyReference() + "\n" + emitterKeyReference() + "\n" + colliderKeyReference() +
         "\n## output\n\n" + describeFields<OutputSettings>(outputKeys());
}

}  // namespace molten
