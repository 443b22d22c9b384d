// Mesh and heightfield colliders and keyframes in scene files: paths relative to the scene file,
// the demo scene's data, and errors that name the scene file, the key and the data file.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "io/strict_json.h"
#include "scene/scene.h"
#include "scene/collider_keys.h"

namespace molten {
namespace {

const std::string kDemo = std::string(MOLTEN_SOURCE_DIR) + "/scenes/volcano_vent.json";

TEST(TerrainScene, DemoLoadsItsDemAndBoulderRelativeToTheSceneFile) {
  const Result<Scene> s = loadScene(kDemo);
  ASSERT_TRUE(s.ok()) << s.error().message;
  ASSERT_EQ(s->colliders.size(), 2u);
  const HeightGrid& cone = *s->colliders[0].terrain;
  EXPECT_EQ(cone.nx(), 73);
  EXPECT_DOUBLE_EQ(cone.x0(), -3.6);
  EXPECT_NEAR(cone.maxHeight(), 1.6, 1e-4);             // the summit (scripts/make_volcano_dem.py)
  EXPECT_NEAR(cone.height(0.9, 0.0), 1.0415, 2e-3);     // the vent's ground, bilinear between nodes
  EXPECT_FALSE(s->colliders[0].temperature.has_value());  // no thermal section: no heat sink
  ASSERT_TRUE(s->colliders[1].mesh);
  EXPECT_LT(s->colliders[1].mesh->distance(Vec3{{2.0, 0.05, s->colliders[1].pivot[2]}}), -0.2);  // inside the boulder
}

TEST(TerrainScene, RelativePathsStartAtTheSceneDirectory) {
  EXPECT_EQ(sceneRelativePath("/a/b/scene.json", "data/x.obj"), "/a/b/data/x.obj");
  EXPECT_EQ(sceneRelativePath("/a/b/scene.json", "../x.obj"), "/a/x.obj");
  EXPECT_EQ(sceneRelativePath("/a/b/scene.json", "/abs/x.obj"), "/abs/x.obj");
  EXPECT_EQ(sceneRelativePath("scene.json", "x.asc"), "x.asc");
}

/// The demo scene with one collider's keys replaced (parsed as if it were the demo file).
Result<Scene> demoWith(int collider, const std::string& key, const std::string& json) {
  nlohmann::json root = readJsonFile(kDemo);
  root["colliders"][collider][key] = nlohmann::json::parse(json);
  return parseScene(root, kDemo);
}

TEST(TerrainScene, BadColliderKeysAndFilesNameTheSceneKeyAndDataFile) {
  struct Case {
    int collider;
    std::string key, json;
    std::vector<std::string> needles;
  };
  const std::string data = std::string(MOLTEN_SOURCE_DIR) + "/scenes/data/";
  const std::vector<Case> cases = {
      {1, "file", "\"data/missing.obj\"", {"colliders[1].file", data + "missing.obj: mesh file not found"}},
      {0, "file", "\"data/missing.asc\"", {"colliders[0].file", data + "missing.asc: height map file not found"}},
      {0, "file", "\"data/boulder.obj\"", {"colliders[0].file", "unknown height map format '.obj'"}},
      {1, "voxel_size", "0.0001", {"colliders[1].voxel_size", "limit 8000000 nodes"}},
      {1, "keys", "[{\"time\": 1}, {\"time\": 1}]", {"colliders[1].keys[1].time", "must increase"}},
      {1, "keys", "[{\"time\": 0, \"spin\": 1}]", {"colliders[1].keys[0].spin"}},
      {0, "vertical_scale", "0", {"colliders[0].vertical_scale", "> 0"}},
  };
  for (const Case& c : cases) {
    const Result<Scene> s = demoWith(c.collider, c.key, c.json);
    ASSERT_FALSE(s.ok()) << c.key << " = " << c.json;
    EXPECT_NE(s.error().message.find(kDemo), std::string::npos) << s.error().message;
    for (const std::string& n : c.needles) EXPECT_NE(s.error().message.find(n), std::string::npos) << s.error().message;
  }
}

TEST(TerrainScene, VelocityAndKeysConflictAndSampledShapesNeed3D) {
  nlohmann::json root = readJsonFile(kDemo);
  root["colliders"][1]["velocity"] = {1, 0, 0};
  root["colliders"][1]["keys"] = nlohmann::json::parse(R"([{"time": 0}])");
  const Result<Scene> both = parseScene(root, kDemo);
  ASSERT_FALSE(both.ok());
  EXPECT_NE(both.error().message.find("colliders[1].keys: give either velocity"), std::string::npos) << both.error().message;
  const Result<Scene> flat = parseScene(nlohmann::json::parse(R"({"name": "s", "dimension": 2, "time": {"frames": 1},
    "particle_spacing": 0.05, "model": {"type": "clavet"}, "output": {"directory": "x"},
    "emitters": [{"type": "sphere", "center": [0, 1], "radius": 0.1}],
    "colliders": [{"type": "heightfield", "file": "x.asc"}]})"), "flat.json");
  ASSERT_FALSE(flat.ok());
  EXPECT_NE(flat.error().message.find("colliders[0].type: \"heightfield\" colliders need a 3D scene"), std::string::npos)
      << flat.error().message;
}

TEST(TerrainScene, AMalformedDataFileIsNamedWithItsLine) {
  const auto dir = std::filesystem::temp_directory_path() / "molten_test_terrain_scene";
  std::filesystem::create_directories(dir / "data");
  std::ofstream(dir / "data" / "rock.obj") << "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nf 1 2 3\nf 1 2 x\n";
  std::ofstream(dir / "scene.json") << R"({"name": "s", "time": {"frames": 1}, "particle_spacing": 0.05,
    "model": {"type": "clavet"}, "output": {"directory": "x"},
    "emitters": [{"type": "sphere", "center": [0, 0, 1], "radius": 0.1}],
    "colliders": [{"type": "mesh", "file": "data/rock.obj"}]})";
  const Result<Scene> s = loadScene((dir / "scene.json").string());
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.error().message.find((dir / "data" / "rock.obj").string() + ":6: bad face index 'x'"), std::string::npos)
      << s.error().message;
}

}  // namespace
}  // namespace molten
