// A resumed run's preview is the uninterrupted run's, byte for byte: the film's framing (which
// grows as the flow spreads) carries over the interruption.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>

#include "io/atomic_file.h"
#include "io/ply.h"
#include "pipeline/preview_hook.h"
#include "pipeline/run.h"
#include "render/film.h"

namespace molten {
namespace {
namespace fs = std::filesystem;

std::string bytes(const fs::path& p) { return readFileBytes(p.string()).value(); }

Scene lavaFlow() {
  auto scene = loadScene(std::string(MOLTEN_SOURCE_DIR) + "/scenes/lava_flow.json",
                         {R"(output.preview={"width": 96, "height": 64, "film": false})"});
  EXPECT_TRUE(scene.ok()) << (scene.ok() ? "" : scene.error().message);
  return scene.value();
}

void run(const Scene& scene, const fs::path& dir, int frames, bool resume) {
  RunOptions o;
  o.outputDirectory = dir.string();
  o.frames = frames;
  o.resume = resume;
  auto done = runScene(scene, o, nullptr);
  ASSERT_TRUE(done.ok()) << done.error().message;
  EXPECT_EQ(done->status, "complete");
}

TEST(RenderResume, ResumedPreviewIsTheUninterruptedOnesByteForByte) {
  const Scene scene = lavaFlow();
  const fs::path root = fs::temp_directory_path() / ("molten_test_resume_" + std::to_string(::getpid()));
  fs::remove_all(root);
  constexpr int kStop = 12, kEnd = 24;
  run(scene, root / "straight", kEnd, false);
  run(scene, root / "resumed", kStop, false);
  run(scene, root / "resumed", kEnd, true);
  for (int f = 1; f <= kEnd; ++f)
    EXPECT_TRUE(bytes(root / "resumed" / "preview" / previewFrameName(f)) ==
                bytes(root / "straight" / "preview" / previewFrameName(f)))
        << "frame " << f;
  // The framing does carry history here: a session that starts afresh at the last frame frames
  // it differently, which is what a resumed run did before its framing was restored.
  auto fresh = makePreviewSession(scene, (root / "fresh").string());
  ASSERT_TRUE(fresh.ok()) << fresh.error().message;
  auto last = readPly((root / "straight" / frameFileName(kEnd)).string());
  ASSERT_TRUE(last.ok());
  ASSERT_TRUE(fresh.value()->addFrame(kEnd, last.value()).ok());
  EXPECT_FALSE(bytes(root / "fresh" / "preview" / previewFrameName(kEnd)) ==
               bytes(root / "straight" / "preview" / previewFrameName(kEnd)));
  fs::remove_all(root);
}

}  // namespace
}  // namespace molten
