#pragma once
// A scene file, parsed and validated. Vectors are stored with three components; 2D scenes use the
// first two (their files give exactly two). Nothing here runs a simulation.
#include <array>
#include <limits>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <variant>
#include <vector>

#include <nlohmann/json.hpp>

#include "core/result.h"
#include "material/thermal_stage.h"
#include "models/clavet.h"
#include "models/seed_field.h"
#include "models/sph.h"

namespace molten {

using Vec3d = std::array<double, 3>;

struct TimeSettings {
  double fps = 24.0;     ///< frames per second, > 0
  int frames = 48;       ///< frames to simulate, >= 1
  int substeps = 8;      ///< fixed steps per frame, >= 1
};

enum class EmitterKind { Box, Sphere, Cylinder, Nozzle, Vent };

/// One entry of "emitters" (keys: scene/emitter_keys.h).
struct EmitterDesc {
  std::string name;
  EmitterKind kind = EmitterKind::Box;
  Vec3d min{}, max{};            ///< box corners, m
  Vec3d center{};                ///< sphere / nozzle centre, cylinder base (bottom disc centre), m
  double radius = 0.0;           ///< sphere / nozzle / cylinder radius, m
  Vec3d axis{0, 0, 1};           ///< cylinder axis from the base, unit (normalised on load)
  double height = 0.0;           ///< cylinder height along the axis, m
  Vec3d velocity{};              ///< initial velocity (fills), m/s
  double spacing = 0.0;          ///< lattice spacing, m (defaults to the scene's particle_spacing)
  double jitter = 0.0;           ///< lattice jitter as a fraction of spacing, [0, 0.5]
  int seed = 1;                  ///< jitter seed, [0, 2e9]
  Vec3d direction{0, 0, -1};     ///< nozzle emission direction (normalised on load)
  double speed = 0.0;            ///< nozzle exit speed, m/s
  double flowRate = 0.0;         ///< nozzle volume rate, m^3/s (or 0 and particleRate)
  double particleRate = 0.0;     ///< nozzle particles per second
  double start = 0.0, stop = 1e30;  ///< nozzle active interval, s
  // vents: scene/vent.h, docs/colliders.md
  double radiusB = 0.0;             ///< vent second semi-axis, m (radius is the first)
  Vec3d majorAxis{1, 0, 0};         ///< vent direction of the first semi-axis (made perpendicular)
  std::vector<std::array<double, 2>> rateKeys;  ///< vent (time s, effusion rate m^3/s), linear
  bool speedFromRate = false;       ///< vent exit speed = rate / area (no "speed" given)
  std::string surface;              ///< vent: collider the opening sits on ("" = as given)
  bool directionFromSurface = false;  ///< vent: direction = the surface normal
  std::optional<double> temperature;  ///< K, emission temperature (thermal scenes; default eruption)
};

/// One entry of "colliders" (keys: scene/collider_keys.h).
struct ColliderDesc {
  std::string name;
  ColliderShape shape = ColliderShape::Plane;
  bool inside = false;
  Vec3d point{}, normal{}, halfExtents{}, pointB{}, velocity{};
  double radius = 0.0, friction = 0.0, stickiness = 0.0, stickDistance = 0.0;
  // sampled shapes and animation: docs/colliders.md
  std::shared_ptr<const SdfGrid> mesh;          ///< type "mesh"
  std::shared_ptr<const HeightGrid> terrain;    ///< type "heightfield"
  std::vector<ColliderKey> keys;                ///< keyframed pose (empty: constant velocity)
  Vec3d pivot{};                                ///< rotation centre, m
  std::optional<double> temperature;  ///< K: held at this temperature (thermal heat sink)
};

struct DomainDesc {
  Vec3d min{}, max{};  ///< particles leaving this box are removed (kill box), m
};

struct OutputSettings {
  std::string directory;              ///< where frames go (relative to the working directory)
  std::string format = "ply";        ///< "ply", or "vdb" (VDB points; needs OpenVDB, docs/meshing.md)
  bool preview = false;               ///< render a preview PNG per frame and a film at the end
  int checkpointEvery = 0;            ///< frames between checkpoints, >= 0; 0: auto (scene/output_keys.h)
  nlohmann::json previewJson;         ///< the raw "preview" section, parsed by the render layer
};

/// The model section: one settings struct per model type (scene/model_keys.h, seed_field_keys.h,
/// sph_keys.h); which one it holds is the model's type.
using ModelSettings = std::variant<ClavetSettings, SeedFieldSettings, SphSettings>;

/// The scene-file name of the model type: "clavet", "seed_field" or "sph".
std::string_view modelName(const ModelSettings& model);
/// The support of the model's pair interactions, m (Clavet's and SPH's kernel radius h; the seed
/// field's h = 2 r). Every stage that works on neighbourhoods (thermal conduction) uses it.
double interactionRadius(const ModelSettings& model);

struct Scene {
  std::string file;                   ///< the file it came from (for messages)
  std::string name;
  int dimension = 3;
  TimeSettings time;
  Vec3d gravity{0.0, 0.0, -9.81};
  double particleSpacing = 0.05;      ///< m, > 0
  double density = 1000.0;            ///< kg/m^3: particle mass = density * spacing^dimension
  ModelSettings model;                ///< the "model" section
  std::vector<EmitterDesc> emitters;
  std::vector<ColliderDesc> colliders;
  std::optional<DomainDesc> domain;
  std::optional<ThermalSettings> thermal;  ///< the "thermal" section (scene/thermal_keys.h)
  OutputSettings output;
  std::optional<double> maxParticles; ///< the particle budget's limit (scene/budget.h); omitted: the default
  nlohmann::json source;              ///< the file's JSON after --set overrides (for the manifest)
};

/// Applies "a.b.c=value" overrides (value parsed as JSON, else taken as a string).
Status applyOverride(nlohmann::json& root, const std::string& assignment);

/// Loads, applies overrides and validates. Errors are one line naming the file and key path.
Result<Scene> loadScene(const std::string& file, const std::vector<std::string>& overrides = {});
Result<Scene> parseScene(const nlohmann::json& root, const std::string& file);

/// Markdown reference of every scene key (generated from the same tables the parser uses).
std::string sceneKeyReference();

}  // namespace molten
