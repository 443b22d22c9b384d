// The frame jobs of `molten render` and `molten mesh`: progress after every frame, frames already
// made by the same job kept (file times unchanged) unless forced or their cache frame changed,
// and one colour range for the whole film from the cache.
#include <gtest/gtest.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <random>
#include <thread>

#include <nlohmann/json.hpp>

#include "io/atomic_file.h"
#include "io/ply.h"
#include "pipeline/mesh_cache.h"
#include "pipeline/render_cache.h"
#include "pipeline/run.h"
#include "scene/scene.h"
#include "render/film.h"

namespace molten {
namespace {
namespace fs = std::filesystem;

ParticleFrame frameOf(const std::vector<Vec3>& xs, const std::vector<float>& ages) {
  ParticleFrame f;
  f.count = xs.size();
  for (const char* n : {"x", "y", "z", "vx", "vy", "vz", "age"})
    f.columns.push_back({n, false, std::vector<float>(xs.size(), 0.0f), {}});
  for (std::size_t i = 0; i < xs.size(); ++i) {
    for (int k = 0; k < 3; ++k) f.columns[std::size_t(k)].values[i] = float(xs[i][k]);
    f.columns[6].values[i] = ages[i];
  }
  f.columns.push_back({"id", true, {}, std::vector<std::uint32_t>(xs.size(), 0)});
  return f;
}

std::vector<Vec3> ball(std::size_t n, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-0.2, 0.2);
  std::vector<Vec3> xs;
  while (xs.size() < n) {
    const Vec3 p{{u(rng), u(rng), u(rng)}};
    if (squaredNorm(p) <= 0.04) xs.push_back(p + Vec3{{0.0, 0.0, 0.3}});
  }
  return xs;
}

fs::path scratch(const std::string& name) {
  const fs::path dir = fs::temp_directory_path() / ("molten_test_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

void writeManifest(const fs::path& dir, int frames, const nlohmann::json& preview = nullptr) {
  nlohmann::json scene = {{"particle_spacing", 0.04}, {"output", {{"directory", "x"}}}};
  if (!preview.is_null()) scene["output"]["preview"] = preview;
  const nlohmann::json manifest = {{"dimension", 3}, {"fps", 24.0}, {"frames_written", frames}, {"scene", scene}};
  ASSERT_TRUE(writeFileAtomic((dir / "manifest.json").string(), manifest.dump()).ok());
}

/// A cache of balls whose frames are an hour old, so that anything made from them is newer.
fs::path ballCache(int frames) {
  const fs::path dir = scratch("batch");
  for (int f = 1; f <= frames; ++f) {
    const auto xs = ball(600, unsigned(f));
    EXPECT_TRUE(writePly((dir / frameFileName(f)).string(), frameOf(xs, std::vector<float>(xs.size(), 0.1f * f))).ok());
    fs::last_write_time(dir / frameFileName(f), fs::file_time_type::clock::now() - std::chrono::hours(1));
  }
  writeManifest(dir, frames);
  return dir;
}

std::vector<fs::file_time_type> times(const fs::path& dir, const std::vector<std::string>& names) {
  std::vector<fs::file_time_type> t;
  for (const std::string& n : names) t.push_back(fs::last_write_time(dir / n));
  return t;
}

TEST(RenderBatch, RenderKeepsItsFramesUnlessForcedOrTheirCacheFrameChanged) {
  const fs::path dir = ballCache(3);
  RenderOptions o;
  o.cache = dir.string();
  o.overrides.width = 64;
  o.overrides.height = 48;
  std::vector<FrameJobProgress> reports;
  o.progress = [&](const FrameJobProgress& p) { reports.push_back(p); };
  auto first = renderCache(o);
  ASSERT_TRUE(first.ok()) << first.error().message;
  EXPECT_EQ(first->rendered, 3);
  ASSERT_EQ(reports.size(), 3u) << "one report per frame";
  EXPECT_EQ(reports.back().done, 3);
  EXPECT_EQ(reports.back().etaSeconds, 0.0);
  const fs::path out = dir / "preview";
  const std::vector<std::string> pngs = {previewFrameName(1), previewFrameName(2), previewFrameName(3)};
  const auto made = times(out, pngs);

  auto again = renderCache(o);
  ASSERT_TRUE(again.ok());
  EXPECT_EQ(again->rendered, 0);
  EXPECT_EQ(again->skipped, 3);
  EXPECT_EQ(times(out, pngs), made) << "nothing rewritten";

  // A re-simulated frame 2 is newer than its picture: only it is drawn again.
  // (Newer than its picture by a millisecond, and the redraw 50 ms later: file times come from the
  // kernel's coarse clock, which can lag clock::now() by a few milliseconds.)
  fs::last_write_time(dir / frameFileName(2), made[1] + std::chrono::milliseconds(1));
  std::this_thread::sleep_for(std::chrono::milliseconds(50));
  auto changed = renderCache(o);
  ASSERT_TRUE(changed.ok());
  EXPECT_EQ(changed->rendered, 1);
  const auto after = times(out, pngs);
  EXPECT_EQ(after[0], made[0]);
  EXPECT_GT(after[1], made[1]);
  EXPECT_EQ(after[2], made[2]);

  // A picture written by someone else (a run's preview in the same directory) is not this job's.
  const std::string png = (out / pngs[0]).string();
  ASSERT_TRUE(writeFileAtomic(png, readFileBytes(png).value()).ok());
  auto foreign = renderCache(o);
  ASSERT_TRUE(foreign.ok());
  EXPECT_EQ(foreign->rendered, 1);

  o.force = true;
  const auto beforeForce = times(out, pngs);
  auto forced = renderCache(o);
  ASSERT_TRUE(forced.ok());
  EXPECT_EQ(forced->rendered, 3);
  const auto forcedTimes = times(out, pngs);
  for (std::size_t k = 0; k < pngs.size(); ++k) EXPECT_GT(forcedTimes[k], beforeForce[k]) << pngs[k];

  // Other settings make other pictures: all redone, without --force.
  o.force = false;
  o.overrides.width = 80;
  auto wider = renderCache(o);
  ASSERT_TRUE(wider.ok());
  EXPECT_EQ(wider->rendered, 3);
  fs::remove_all(dir);
}

TEST(RenderBatch, MeshKeepsItsFramesUnlessForced) {
  if (!vdbAvailable()) GTEST_SKIP() << vdbUnavailableMessage("molten mesh");  // an OFF build, or no plug-in
  const fs::path dir = ballCache(2);
  MeshOptions o;
  o.cache = dir.string();
  int reports = 0;
  o.progress = [&](const FrameJobProgress&) { ++reports; };
  auto first = meshCache(o);
  ASSERT_TRUE(first.ok()) << first.error().message;
  EXPECT_EQ(first->meshed, 2);
  EXPECT_EQ(reports, 2);
  EXPECT_GT(first->triangles, 100u);
  const std::vector<std::string> meshes = {meshFileName(1), meshFileName(2)};
  const auto made = times(dir / "mesh", meshes);
  auto again = meshCache(o);
  ASSERT_TRUE(again.ok());
  EXPECT_EQ(again->skipped, 2);
  EXPECT_EQ(times(dir / "mesh", meshes), made);
  o.force = true;
  auto forced = meshCache(o);
  ASSERT_TRUE(forced.ok());
  EXPECT_EQ(forced->meshed, 2);
  const auto redone = times(dir / "mesh", meshes);
  EXPECT_GT(redone[0], made[0]);
  EXPECT_GT(redone[1], made[1]);
  fs::remove_all(dir);
}

std::string fileBytes(const fs::path& p) { return readFileBytes(p.string()).value(); }

TEST(RenderBatch, RenderColoursEveryFrameWithTheCachesRange) {
  // Frame 1: ages 0, 5, 10; frame 2: 0, 5, 20. The age-5 particle is in view; the others stand
  // behind the camera, so the two pictures are equal exactly when age 5 has one colour.
  const fs::path dir = scratch("range");
  const std::vector<Vec3> xs = {Vec3{{0.0, -10.0, 0.0}}, Vec3{{0.0, 0.0, 0.0}}, Vec3{{0.0, -10.0, 0.5}}};
  ASSERT_TRUE(writePly((dir / frameFileName(1)).string(), frameOf(xs, {0.0f, 5.0f, 10.0f})).ok());
  ASSERT_TRUE(writePly((dir / frameFileName(2)).string(), frameOf(xs, {0.0f, 5.0f, 20.0f})).ok());
  std::vector<Vec3> gone = xs;
  gone[1] = Vec3{{0.3, -10.0, 0.0}};  // frame 3: the age-5 particle out of view too
  ASSERT_TRUE(writePly((dir / frameFileName(3)).string(), frameOf(gone, {0.0f, 5.0f, 10.0f})).ok());
  writeManifest(dir, 3, {{"width", 64}, {"height", 48}, {"ground", false}, {"radius", 0.3},
                         {"camera", {{"position", {0, -3, 0}}, {"look_at", {0, 0, 0}}}}});
  RenderOptions o;
  o.cache = dir.string();
  auto done = renderCache(o);
  ASSERT_TRUE(done.ok()) << done.error().message;
  const std::string a = fileBytes(dir / "preview" / previewFrameName(1));
  EXPECT_NE(a, fileBytes(dir / "preview" / previewFrameName(3))) << "the particle is in the picture";
  EXPECT_EQ(a, fileBytes(dir / "preview" / previewFrameName(2)));
  fs::remove_all(dir);
}

TEST(RenderBatch, RenderDrawsTheCachedScenesColliders) {
  // lava_flow's slope is a plane collider: molten render re-reads the scene from the manifest and
  // draws it; a manifest that names no scene gets the particles alone and a warning.
  auto scene = loadScene(std::string(MOLTEN_SOURCE_DIR) + "/scenes/lava_flow.json");
  ASSERT_TRUE(scene.ok()) << scene.error().message;
  const fs::path dir = scratch("world");
  RunOptions run;
  run.outputDirectory = (dir / "cache").string();
  run.frames = 6;
  ASSERT_TRUE(runScene(scene.value(), run, nullptr).ok());
  RenderOptions o;
  o.cache = (dir / "cache").string();
  o.overrides.width = 96;
  o.overrides.height = 64;
  o.outputDirectory = (dir / "with").string();
  auto with = renderCache(o);
  ASSERT_TRUE(with.ok()) << with.error().message;
  EXPECT_EQ(with->warning, "");
  nlohmann::json manifest = nlohmann::json::parse(fileBytes(dir / "cache" / "manifest.json"));
  manifest.erase("scene_file");
  ASSERT_TRUE(writeFileAtomic((dir / "cache" / "manifest.json").string(), manifest.dump()).ok());
  o.outputDirectory = (dir / "without").string();
  auto without = renderCache(o);
  ASSERT_TRUE(without.ok()) << without.error().message;
  EXPECT_NE(without->warning.find("colliders not drawn"), std::string::npos) << without->warning;
  EXPECT_FALSE(fileBytes(dir / "with" / previewFrameName(6)) == fileBytes(dir / "without" / previewFrameName(6)));
  fs::remove_all(dir);
}

}  // namespace
}  // namespace molten
