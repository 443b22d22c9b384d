// The emitter and collider key tables drive the parser: every key a table marks required is
// reported missing when omitted, keys of another type are refused, and the key reference lists
// every key of every table.
#include <gtest/gtest.h>

#include <span>

#include <fmt/format.h>

#include "scene/collider_keys.h"
#include "scene/emitter_keys.h"

namespace molten {
namespace {

nlohmann::json sceneWith(const nlohmann::json& emitter, const nlohmann::json& colliders, int dimension = 3) {
  nlohmann::json j = nlohmann::json::parse(R"({"name": "k", "time": {"frames": 1}, "particle_spacing": 0.01,
    "model": {"type": "clavet", "radius": 0.03}, "output": {"directory": "x"}})");
  j["dimension"] = dimension;
  j["emitters"] = nlohmann::json::array({emitter});
  if (!colliders.is_null()) j["colliders"] = colliders;
  return j;
}

std::string errorOf(const nlohmann::json& scene) {
  const Result<Scene> s = parseScene(scene, "k.json");
  return s.ok() ? std::string("(parsed)") : s.error().message;
}

const nlohmann::json kBox = {{"type", "box"}, {"min", {0, 0, 0}}, {"max", {0.05, 0.05, 0.05}}};

/// A smallest valid entry of each type (the tables' required keys, and what cross-key rules ask).
const std::pair<EmitterKind, nlohmann::json> kEmitters[] = {
    {EmitterKind::Box, kBox},
    {EmitterKind::Sphere, {{"type", "sphere"}, {"center", {0, 0, 0}}, {"radius", 0.03}}},
    {EmitterKind::Cylinder, {{"type", "cylinder"}, {"base", {0, 0, 0}}, {"radius", 0.03}, {"height", 0.05}}},
    {EmitterKind::Nozzle, {{"type", "nozzle"}, {"center", {0, 0, 0}}, {"radius", 0.02}, {"direction", {0, 0, -1}},
                           {"speed", 1.0}, {"flow_rate", 1e-4}}},
    {EmitterKind::Vent, {{"type", "vent"}, {"center", {0, 0, 0}}, {"radius", 0.02}, {"direction", {0, 0, 1}},
                         {"rate", 1e-4}}},
};

const std::pair<ColliderShape, nlohmann::json> kColliders[] = {
    {ColliderShape::Plane, {{"type", "plane"}, {"point", {0, 0, 0}}, {"normal", {0, 0, 1}}}},
    {ColliderShape::Box, {{"type", "box"}, {"center", {0, 0, 0}}, {"size", {1, 1, 1}}, {"inside", true}}},
    {ColliderShape::Sphere, {{"type", "sphere"}, {"center", {0, 0, -1}}, {"radius", 0.5}}},
    {ColliderShape::Capsule, {{"type", "capsule"}, {"a", {0, 0, -1}}, {"b", {1, 0, -1}}, {"radius", 0.2}}},
};

TEST(EmitterColliderKeys, EveryRequiredKeyOfEveryTypeIsReportedMissing) {
  for (const auto& [kind, entry] : kEmitters) {
    ASSERT_EQ(errorOf(sceneWith(entry, nullptr)), "(parsed)") << entry.dump();
    int required = 0;
    for (const auto& f : emitterTypeKeys(kind, 3)) {
      if (!f.required) continue;
      ++required;
      nlohmann::json cut = entry;
      cut.erase(f.key);
      EXPECT_EQ(errorOf(sceneWith(cut, nullptr)), fmt::format("k.json: emitters[0].{}: missing required key", f.key));
    }
    EXPECT_GE(required, 2) << entry.dump();
  }
  nlohmann::json untyped = kBox;
  untyped.erase("type");
  EXPECT_EQ(errorOf(sceneWith(untyped, nullptr)), "k.json: emitters[0].type: missing required key");

  for (const auto& [shape, entry] : kColliders) {
    ASSERT_EQ(errorOf(sceneWith(kBox, nlohmann::json::array({entry}))), "(parsed)") << entry.dump();
    int required = 0;
    for (const auto& f : colliderShapeKeys(shape)) {
      if (!f.required) continue;
      ++required;
      nlohmann::json cut = entry;
      cut.erase(f.key);
      EXPECT_EQ(errorOf(sceneWith(kBox, nlohmann::json::array({cut}))), fmt::format("k.json: colliders[0].{}: missing required key", f.key));
    }
    EXPECT_GE(required, 2) << entry.dump();
  }
}

TEST(EmitterColliderKeys, KeysOfAnotherTypeOrDimensionAreRefused) {
  const auto unknown = [](const nlohmann::json& scene, const std::string& path) {
    const std::string message = errorOf(scene);
    EXPECT_NE(message.find(path), std::string::npos) << message;
    EXPECT_NE(message.find("unknown key"), std::string::npos) << message;
  };
  nlohmann::json box = kBox;
  box["radius"] = 0.1;  // a sphere's key
  unknown(sceneWith(box, nullptr), "emitters[0].radius");
  nlohmann::json plane = kColliders[0].second;
  plane["inside"] = true;  // a plane has no inside
  unknown(sceneWith(kBox, nlohmann::json::array({plane})), "colliders[0].inside");
  const nlohmann::json slot = {{"type", "vent"}, {"center", {0, 0}}, {"radius", 0.02}, {"radius_b", 0.01},
                               {"direction", {0, 1}}, {"rate", 0.01}};
  const nlohmann::json square = {{"type", "box"}, {"min", {0, 0}}, {"max", {0.05, 0.05}}};
  unknown(sceneWith(slot, nullptr, 2), "emitters[0].radius_b");  // a 2D vent is a slot: one half-width
  nlohmann::json slot2 = slot;
  slot2.erase("radius_b");
  EXPECT_EQ(errorOf(sceneWith(slot2, nullptr, 2)), "(parsed)");
  EXPECT_EQ(errorOf(sceneWith(square, nullptr, 2)), "(parsed)");
}

TEST(EmitterColliderKeys, ValuesAreCheckedAgainstTheTablesRangesAndCrossKeyRules) {
  nlohmann::json jitter = kBox;
  jitter["jitter"] = 0.6;
  EXPECT_EQ(errorOf(sceneWith(jitter, nullptr)), "k.json: emitters[0].jitter: must be >= 0.0, <= 0.5 (got 0.6)");
  nlohmann::json both = kEmitters[3].second;
  both["particle_rate"] = 100.0;
  EXPECT_NE(errorOf(sceneWith(both, nullptr)).find("give exactly one of flow_rate"), std::string::npos);
  nlohmann::json neither = kEmitters[4].second;
  neither.erase("rate");
  EXPECT_NE(errorOf(sceneWith(neither, nullptr)).find("emitters[0].rate: give exactly one of rate"), std::string::npos);
  nlohmann::json flat = kColliders[1].second;
  flat["size"] = {1, 0, 1};
  EXPECT_EQ(errorOf(sceneWith(kBox, nlohmann::json::array({flat}))), "k.json: colliders[0].size: every entry must be > 0");
  nlohmann::json sticky = kColliders[0].second;
  sticky["stickiness"] = 5.0;
  EXPECT_EQ(errorOf(sceneWith(kBox, nlohmann::json::array({sticky}))), "k.json: colliders[0].stick_distance: must be > 0 when stickiness is set");

  const Result<Scene> scene = parseScene(sceneWith(kEmitters[4].second, nlohmann::json::array({kColliders[3].second})), "k.json");
  ASSERT_TRUE(scene.ok()) << scene.error().message;
  const EmitterDesc& vent = scene->emitters[0];
  EXPECT_EQ(vent.name, "emitter0");
  EXPECT_EQ(vent.spacing, 0.01);       // particle_spacing
  EXPECT_EQ(vent.radiusB, vent.radius);  // radius_b defaults to radius
  EXPECT_TRUE(vent.speedFromRate);
  ASSERT_EQ(vent.rateKeys.size(), 1u);
  EXPECT_EQ(vent.rateKeys[0][1], 1e-4);
  const ColliderDesc& capsule = scene->colliders[0];
  EXPECT_EQ(capsule.name, "collider0");
  EXPECT_EQ(capsule.pivot, (Vec3d{0.5, 0.0, -1.0}));  // the axis's midpoint
}

TEST(EmitterColliderKeys, TheKeyReferenceListsEveryKeyOfEveryTable) {
  const std::string reference = sceneKeyReference();
  const auto listed = [&](const char* key, const std::string& section) {
    const std::size_t at = reference.find(section);
    ASSERT_NE(at, std::string::npos) << section;
    const std::size_t end = reference.find("\n#", at + section.size());
    EXPECT_NE(reference.substr(at, end - at).find(fmt::format("| `{}` |", key)), std::string::npos)
        << key << " in " << section;
  };
  for (const auto& f : emitterKeys()) listed(f.key, "## emitters (every type)");
  for (const auto& [kind, entry] : kEmitters)
    for (const auto& f : emitterTypeKeys(kind, 3))
      listed(f.key, fmt::format("### emitters (type \"{}\")", entry["type"].get<std::string>()));
  for (const auto& f : colliderKeys()) listed(f.key, "## colliders (every type)");
  for (const auto& [shape, entry] : kColliders)
    for (const auto& f : colliderShapeKeys(shape))
      listed(f.key, fmt::format("### colliders (type \"{}\")", entry["type"].get<std::string>()));
  for (const auto& f : meshColliderKeys()) listed(f.key, "### colliders (type \"mesh\", 3D)");
  for (const auto& f : heightfieldKeys()) listed(f.key, "### colliders (type \"heightfield\", 3D)");
  for (const auto& f : colliderMotionKeys()) listed(f.key, "### colliders: motion (every type)");
}

}  // namespace
}  // namespace molten
