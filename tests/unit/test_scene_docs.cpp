// The model key reference in docs/scene_format.md is the one the parser's tables generate.
#include <gtest/gtest.h>

#include "io/atomic_file.h"
#include "scene/scene.h"

TEST(SceneDocs, KeyReferenceMatchesTheParserTables) {
  const auto text = molten::readFileBytes(std::string(MOLTEN_SOURCE_DIR) + "/docs/scene_format.md");
  ASSERT_TRUE(text.ok()) << text.error().message;
  EXPECT_NE(text->find(molten::sceneKeyReference()), std::string::npos)
      << "regenerate the tables at the end of docs/scene_format.md with `molten keys`";
}
