// The model key reference in docs/scene_format.md is the one the parser's tables generate.
#include <gtest/gtest.h>

#include <fstream>
#include <sstream>

#include "scene/scene.h"

TEST(SceneDocs, KeyReferenceMatchesTheParserTables) {
  std::ifstream in(std::string(MOLTEN_SOURCE_DIR) + "/docs/scene_format.md");
  ASSERT_TRUE(in) << "docs/scene_format.md missing";
  std::stringstream text;
  text << in.rdbuf();
  EXPECT_NE(text.str().find(molten::sceneKeyReference()), std::string::npos)
      << "regenerate the tables at the end of docs/scene_format.md with `molten keys`";
}
