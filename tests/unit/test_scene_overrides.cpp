// --set overrides (scene/scene.cpp applyOverride): object keys and list indices, and their errors.
#include <gtest/gtest.h>

#include <string>

#include "scene/scene.h"

namespace molten {
namespace {

const std::string kDam = std::string(MOLTEN_SOURCE_DIR) + "/scenes/lava_dam_break_sph.json";

TEST(SceneOverrides, NumberIndexesAList) {
  const Result<Scene> base = loadScene(kDam, {});
  ASSERT_TRUE(base.ok()) << base.error().message;
  ASSERT_EQ(base->colliders.size(), 1u);
  EXPECT_EQ(base->colliders[0].friction, 1.0);
  const Result<Scene> slip = loadScene(kDam, {"colliders.0.friction=0.25", "emitters.0.max=[0.4, 0.8, 0.8]"});
  ASSERT_TRUE(slip.ok()) << slip.error().message;
  EXPECT_EQ(slip->colliders[0].friction, 0.25);
}

TEST(SceneOverrides, BadListPathsNameTheIndexAndTheList) {
  const Result<Scene> range = loadScene(kDam, {"colliders.3.friction=0"});
  ASSERT_FALSE(range.ok());
  EXPECT_NE(range.error().message.find("index 3 is out of range ('colliders' has 1 entries)"), std::string::npos)
      << range.error().message;
  const Result<Scene> name = loadScene(kDam, {"colliders.tank.friction=0"});
  ASSERT_FALSE(name.ok());
  EXPECT_NE(name.error().message.find("'colliders' is a list: expected an index, not 'tank'"), std::string::npos)
      << name.error().message;
  const Result<Scene> scalar = loadScene(kDam, {"particle_spacing.x=1"});
  ASSERT_FALSE(scalar.ok());
  EXPECT_NE(scalar.error().message.find("'x' is not inside an object or a list"), std::string::npos)
      << scalar.error().message;
}

TEST(SceneOverrides, AKeyPathDeeperThanAFileMayBeIsRefused) {
  // 60,000 levels (a 120 kB argument) overflowed the stack in the scene checks.
  std::string deep;
  for (int k = 0; k < 60000; ++k) deep += "a.";
  const Result<Scene> s = loadScene(kDam, {deep + "b=1"});
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.error().message.find("the key path is nested deeper than 64 levels"), std::string::npos)
      << s.error().message.substr(0, 300);
  EXPECT_LT(s.error().message.size(), 300u);
  // At the limit's edge the path is read and its first key judged by the scene's tables.
  std::string edge;
  for (int k = 0; k < 63; ++k) edge += "a.";
  const Result<Scene> e = loadScene(kDam, {edge + "b=1"});
  ASSERT_FALSE(e.ok());
  EXPECT_NE(e.error().message.find("a: unknown key"), std::string::npos) << e.error().message;
}

}  // namespace
}  // namespace molten
