#include "scene/emitter_keys.h"

#include <cmath>
#include <span>

#include <fmt/format.h>

namespace molten {
namespace {

using E = EmitterDesc;
using Keys = std::vector<FieldSpec<E>>;
constexpr const char* kTypeNames[] = {"box", "sphere", "cylinder", "nozzle", "vent"};

/// Vent "rate": a constant effusion rate, the one key of a constant schedule.
void readConstantRate(const ObjectReader& r, const char* key, E& e, int) {
  e.rateKeys = {{0.0, r.number(key, kPositive)}};
}

/// Vent "rate_keys": [{"time": s, "rate": m^3/s}, ...], times increasing; linear in between.
void readRateKeys(const ObjectReader& r, const char* key, E& e, int) {
  e.rateKeys.clear();
  for (const ObjectReader& k : r.objects(key)) {
    const double t = k.number("time", kNonNegative), q = k.number("rate", kNonNegative);
    if (!e.rateKeys.empty() && !(t > e.rateKeys.back()[0])) k.fail("time", "key times must increase");
    k.finish();
    e.rateKeys.push_back({t, q});
  }
  if (e.rateKeys.empty()) r.fail(key, "needs at least one {\"time\", \"rate\"} key");
}

Keys activeWindowKeys() {
  return {
      {"start", &E::start, "s", kNonNegative, "emission begins"},
      {"stop", &E::stop, "s", kNonNegative, "emission ends (later than start)", "never"},
  };
}

Keys concat(Keys a, const Keys& b) {
  a.insert(a.end(), b.begin(), b.end());
  return a;
}

}  // namespace

const std::vector<FieldSpec<EmitterDesc>>& emitterKeys() {
  static const Keys table = {
      {"type",
       ChoiceField<E>{{std::begin(kTypeNames), std::end(kTypeNames)},
                      [](E& e, int v) { e.kind = EmitterKind(v); },
                      [](const E& e) { return int(e.kind); }},
       "", kAny, "box, sphere and cylinder fill a volume at the start; nozzle and vent emit over time", nullptr,
       kRequired},
      {"name", &E::name, "", kAny, "a label", "\"emitter<index>\""},
      {"spacing", &E::spacing, "m", kPositive, "lattice spacing of the emitted particles", "particle_spacing"},
      {"velocity", &E::velocity, "m/s", kAny, "initial velocity of a fill"},
      {"jitter", &E::jitter, "1", Range{0.0, 0.5}, "random lattice offset as a fraction of spacing"},
      {"seed", &E::seed, "", Range{0, 2e9}, "seed of the jitter"},
      {"temperature", &E::temperature, "K", kPositive,
       "emission temperature (thermal scenes; otherwise it only labels the particles for rendering)",
       "the material's eruption temperature"},
  };
  return table;
}

std::vector<FieldSpec<EmitterDesc>> emitterTypeKeys(EmitterKind kind, int dimension) {
  switch (kind) {
    case EmitterKind::Box:
      return {
          {"min", &E::min, "m", kAny, "lower corner", nullptr, kRequired},
          {"max", &E::max, "m", kAny, "upper corner (above min on every axis)", nullptr, kRequired},
      };
    case EmitterKind::Sphere:
      return {
          {"center", &E::center, "m", kAny, "centre", nullptr, kRequired},
          {"radius", &E::radius, "m", kPositive, "radius", nullptr, kRequired},
      };
    case EmitterKind::Cylinder:  // in 2D: the rectangle that is the cylinder's section through its axis
      return {
          {"base", &E::center, "m", kAny, "centre of the bottom disc", nullptr, kRequired},
          {"axis", &E::axis, "1", kAny, "axis direction from the base (normalised)", "up: +z (+y in 2D)"},
          {"radius", &E::radius, "m", kPositive, "radius", nullptr, kRequired},
          {"height", &E::height, "m", kPositive, "length along the axis", nullptr, kRequired},
      };
    case EmitterKind::Nozzle:
      return concat(
          {
              {"center", &E::center, "m", kAny, "centre of the opening", nullptr, kRequired},
              {"radius", &E::radius, "m", kPositive, "radius of the opening", nullptr, kRequired},
              {"direction", &E::direction, "1", kAny, "emission direction (normalised)", nullptr, kRequired},
              {"speed", &E::speed, "m/s", kPositive, "exit speed", nullptr, kRequired},
              {"flow_rate", &E::flowRate, "m^3/s", kPositive, "volume rate (give this or particle_rate)", "none"},
              {"particle_rate", &E::particleRate, "1/s", kPositive, "particles per second (or flow_rate)", "none"},
          },
          activeWindowKeys());
    case EmitterKind::Vent: {
      Keys keys = {
          {"center", &E::center, "m", kAny, "centre of the opening", nullptr, kRequired},
          {"radius", &E::radius, "m", kPositive, "(first) semi-axis of the opening", nullptr, kRequired},
          {"surface", &E::surface, "", kAny, "collider the opening sits on (placed on it, facing its normal)"},
          {"direction", &E::direction, "1", kAny, "effusion direction (normalised)",
           "the surface's normal (required without surface)"},
          {"rate", StructuredField<E>{"> 0", readConstantRate}, "m^3/s", kPositive,
           "constant effusion rate (give this or rate_keys)"},
          {"rate_keys", StructuredField<E>{"list of {time, rate}", readRateKeys}, "s, m^3/s", kAny,
           "effusion rate keyframes, linear in between and held beyond"},
          {"speed", &E::speed, "m/s", kPositive, "exit speed", "rate / opening area"},
      };
      if (dimension == 3)
        keys.insert(keys.begin() + 2,
                    {{"radius_b", &E::radiusB, "m", kPositive, "second semi-axis", "radius"},
                     {"major_axis", &E::majorAxis, "1", kAny, "direction of the first semi-axis (made perpendicular)"}});
      return concat(std::move(keys), activeWindowKeys());
    }
  }
  return {};
}

EmitterDesc parseEmitter(const ObjectReader& r, const Scene& scene, std::size_t index) {
  const int dim = scene.dimension;
  EmitterDesc e;
  e.name = fmt::format("emitter{}", index);
  e.spacing = scene.particleSpacing;
  readFields(r, e, std::span<const FieldSpec<E>>(emitterKeys()), dim);
  // Defaults that follow from the scene or from other keys.
  if (e.kind == EmitterKind::Cylinder) {
    e.axis = {};
    e.axis[dim - 1] = 1.0;
  }
  if (e.kind == EmitterKind::Vent) {
    e.directionFromSurface = !r.string("surface", "").empty() && !r.has("direction");
    if (e.directionFromSurface) e.direction = {0.0, 0.0, 1.0};  // placed on the surface by the simulation
    else if (!r.has("direction")) r.fail("direction", "missing required key (or give surface)");
    if (r.has("rate") == r.has("rate_keys"))
      r.fail("rate", "give exactly one of rate (m^3/s) or rate_keys ([{\"time\": s, \"rate\": m^3/s}, ...])");
  }
  readFields(r, e, std::span<const FieldSpec<E>>(emitterTypeKeys(e.kind, dim)), dim);
  switch (e.kind) {
    case EmitterKind::Box:
      for (int k = 0; k < dim; ++k)
        if (!(e.max[k] > e.min[k])) r.fail("max", fmt::format("must exceed min on axis {}", k));
      break;
    case EmitterKind::Cylinder:
      normaliseVector(r, "axis", e.axis, dim);
      break;
    case EmitterKind::Nozzle:
      normaliseVector(r, "direction", e.direction, dim);
      if (r.has("flow_rate") == r.has("particle_rate"))
        r.fail("flow_rate", "give exactly one of flow_rate (m^3/s) or particle_rate (1/s)");
      break;
    case EmitterKind::Vent:
      if (dim != 3 || !r.has("radius_b")) e.radiusB = e.radius;
      if (!e.directionFromSurface) normaliseVector(r, "direction", e.direction, dim);
      e.speedFromRate = !r.has("speed");
      break;
    case EmitterKind::Sphere:
      break;
  }
  if ((e.kind == EmitterKind::Nozzle || e.kind == EmitterKind::Vent) && e.stop <= e.start)
    r.fail("stop", "must be later than start");
  r.finish();
  return e;
}

void checkVentSurfaces(const Scene& scene) {
  for (std::size_t i = 0; i < scene.emitters.size(); ++i) {
    const std::string& name = scene.emitters[i].surface;
    if (name.empty()) continue;
    bool found = false;
    for (const ColliderDesc& c : scene.colliders) found = found || c.name == name;
    if (!found) throw SettingsError(fmt::format("{}: emitters[{}].surface: no collider named \"{}\"", scene.file, i, name));
  }
}

std::string emitterKeyReference() {
  std::string out = "## emitters (every type)\n\n" + describeFields(std::span<const FieldSpec<E>>(emitterKeys()));
  for (int k = 0; k < int(std::size(kTypeNames)); ++k) {
    const EmitterKind kind = EmitterKind(k);
    out += fmt::format("\n### emitters (type \"{}\")\n\n", kTypeNames[k]);
    out += describeFields(std::span<const FieldSpec<E>>(emitterTypeKeys(kind, 3)));
    if (kind == EmitterKind::Vent) out += "\nIn 2D a vent is a slot: `radius_b` and `major_axis` are not keys.\n";
  }
  return out;
}

}  // namespace molten
