// VDB point caches: what writeVdbPoints stores is read back here with OpenVDB itself (an
// independent reader), and through molten's reader, with counts and attribute values preserved;
// a run with "output": {"format": "vdb"} writes .vdb frames that `molten info` can read.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <map>

#include <openvdb/openvdb.h>
#include <openvdb/io/File.h>
#include <openvdb/points/PointCount.h>
#include <openvdb/points/PointDataGrid.h>

#include "io/strict_json.h"
#include "pipeline/cache_frames.h"
#include "pipeline/mesh_cache.h"
#include "pipeline/render_cache.h"
#include "pipeline/run.h"
#include "scene/scene.h"
#include "vdb/vdb.h"
#include "vdb_fixtures.h"

namespace molten {
namespace {
namespace fs = std::filesystem;
namespace vp = openvdb::points;

constexpr float kPositionTolerance = 1e-5f;  // m: P is stored as a float offset within its voxel

/// A per-process scratch directory, removed when the test program exits.
fs::path scratch(const std::string& name) {
  struct Dir {
    fs::path path = fs::temp_directory_path() / ("molten_test_vdb_" + std::to_string(::getpid()));
    Dir() { fs::create_directories(path); }
    ~Dir() { std::error_code ec; fs::remove_all(path, ec); }
  };
  static const Dir dir;
  return dir.path / name;
}

struct Stored {
  openvdb::Vec3f x, v;
  float age = 0.0f, temperature = 0.0f;
};

/// Reads the grid with OpenVDB directly: id -> stored values.
std::map<std::int32_t, Stored> readWithOpenVdb(const std::string& path, std::size_t& count) {
  openvdb::initialize();
  openvdb::io::File file(path);
  file.open();
  auto grid = openvdb::gridPtrCast<vp::PointDataGrid>(file.readGrid("points"));
  file.close();
  count = std::size_t(vp::pointCount(grid->tree()));
  std::map<std::int32_t, Stored> out;
  for (auto leaf = grid->tree().cbeginLeaf(); leaf; ++leaf) {
    vp::AttributeHandle<openvdb::Vec3f> P(leaf->constAttributeArray("P")), v(leaf->constAttributeArray("v"));
    vp::AttributeHandle<float> age(leaf->constAttributeArray("age")), t(leaf->constAttributeArray("temperature"));
    vp::AttributeHandle<std::int32_t> id(leaf->constAttributeArray("id"));
    for (auto i = leaf->beginIndexOn(); i; ++i) {
      const openvdb::Vec3d world = grid->transform().indexToWorld(P.get(*i) + i.getCoord().asVec3d());
      out[id.get(*i)] = {openvdb::Vec3f(world), v.get(*i), age.get(*i), t.get(*i)};
    }
  }
  return out;
}

TEST(VdbPoints, OpenVdbReadsBackEveryPointAndAttribute) {
  const ParticleFrame f = testing::latticeBall(0.3, 0.04, {1.0, -2.0, 0.5});
  const std::string path = scratch("points.vdb").string();
  ASSERT_TRUE(writeVdbPoints(path, f).ok());
  EXPECT_FALSE(fs::exists(path + ".tmp" + std::to_string(::getpid()))) << "temporary file left behind";
  std::size_t count = 0;
  const auto stored = readWithOpenVdb(path, count);
  ASSERT_EQ(count, f.count);
  ASSERT_EQ(stored.size(), f.count) << "ids not unique after the round trip";
  for (std::size_t i = 0; i < f.count; ++i) {
    const Stored& s = stored.at(std::int32_t(f.column("id")->ids[i]));
    for (int k = 0; k < 3; ++k) {
      ASSERT_NEAR(s.x[k], f.columns[std::size_t(k)].values[i], kPositionTolerance);
      ASSERT_EQ(s.v[k], f.columns[std::size_t(3 + k)].values[i]);
    }
    ASSERT_EQ(s.age, f.column("age")->values[i]);
    ASSERT_EQ(s.temperature, f.column("temperature")->values[i]);
  }
}

TEST(VdbPoints, MoltenReaderRestoresColumnsOrderAndValues) {
  ParticleFrame f = testing::latticeBall(0.3, 0.04);
  f.comments = {"frame 7", "time 0.29"};
  const std::string path = scratch("round_trip.vdb").string();
  ASSERT_TRUE(writeVdbPoints(path, f).ok());
  auto back = readCacheFrame(path);  // by extension: the VDB reader
  ASSERT_TRUE(back.ok()) << back.error().message;
  ASSERT_EQ(back->count, f.count);
  EXPECT_EQ(back->comments, f.comments);
  ASSERT_EQ(back->columns.size(), f.columns.size());
  for (std::size_t c = 0; c < f.columns.size(); ++c) {
    const PlyColumn &a = f.columns[c], &b = back->columns[c];
    ASSERT_EQ(b.name, a.name);
    ASSERT_EQ(b.integer, a.integer) << a.name;
    EXPECT_EQ(b.ids, a.ids) << a.name;  // sorted back into id order
    for (std::size_t i = 0; i < a.values.size(); ++i)
      ASSERT_NEAR(b.values[i], a.values[i], c < 3 ? kPositionTolerance : 0.0f) << a.name;
  }
}

TEST(VdbPoints, EmptyFrameRoundTripsWithItsColumnNames) {
  const ParticleFrame f = testing::latticeBall(0.3, 0.04);
  ParticleFrame empty;
  for (const PlyColumn& c : f.columns) empty.columns.push_back({c.name, c.integer, {}, {}});
  const std::string path = scratch("empty.vdb").string();
  ASSERT_TRUE(writeVdbPoints(path, empty).ok());
  auto back = readVdbPoints(path);
  ASSERT_TRUE(back.ok()) << back.error().message;
  EXPECT_EQ(back->count, 0u);
  ASSERT_EQ(back->columns.size(), f.columns.size());
  EXPECT_EQ(back->columns[7].name, "id");
}

TEST(VdbPoints, NotAVdbFileIsAOneLineError) {
  const std::string path = scratch("not.vdb").string();
  { std::ofstream(path) << "hello"; }
  auto back = readVdbPoints(path);
  ASSERT_FALSE(back.ok());
  EXPECT_NE(back.error().message.find(path), std::string::npos);
  EXPECT_EQ(back.error().message.find('\n'), std::string::npos);
}

TEST(VdbPoints, RunWithVdbFormatWritesVdbFramesThatInfoReads) {
  const std::string dir = scratch("run_cache").string();
  auto scene = loadScene(std::string(MOLTEN_SOURCE_DIR) + "/scenes/lava_blob_incline.json",
                         {"output.format=\"vdb\"", "time.frames=2"});
  ASSERT_TRUE(scene.ok()) << scene.error().message;
  RunOptions options;
  options.outputDirectory = dir;
  options.overwrite = true;  // the cache of an earlier test run
  auto run = runScene(scene.value(), options, nullptr);
  ASSERT_TRUE(run.ok()) << run.error().message;
  ASSERT_EQ(run->framesWritten, 2);
  const nlohmann::json m = readJsonFile(dir + "/manifest.json");
  EXPECT_EQ(m["format"], "vdb");
  EXPECT_EQ(m["frames"][1]["file"], "frame_0002.vdb");
  auto frame = readVdbPoints(dir + "/frame_0002.vdb");
  ASSERT_TRUE(frame.ok()) << frame.error().message;
  EXPECT_EQ(frame->count, run->particles);
  auto text = describeCache(dir);
  ASSERT_TRUE(text.ok()) << text.error().message;
  EXPECT_NE(text->find("format: vdb"), std::string::npos) << text.value();
  EXPECT_NE(text->find(std::to_string(run->particles) + " particles"), std::string::npos) << text.value();
  // The other cache readers take the VDB frames too.
  MeshOptions mesh;
  mesh.cache = dir;
  mesh.frames = "2";
  mesh.levelSets = true;
  auto meshed = meshCache(mesh);
  ASSERT_TRUE(meshed.ok()) << meshed.error().message;
  EXPECT_GT(meshed->triangles, 100u);
  EXPECT_TRUE(fs::exists(dir + "/mesh/surface_0002.ply"));
  ASSERT_TRUE(fs::exists(dir + "/mesh/surface_0002.vdb"));
  {  // the level set: inside (negative) at the particles' centroid, outside (positive) far away
    openvdb::io::File file(dir + "/mesh/surface_0002.vdb");
    file.open();
    auto sdf = openvdb::gridPtrCast<openvdb::FloatGrid>(file.readGrid("surface"));
    file.close();
    ASSERT_TRUE(sdf);
    EXPECT_EQ(sdf->getGridClass(), openvdb::GRID_LEVEL_SET);
    openvdb::Vec3d centroid(0.0);
    for (std::size_t i = 0; i < frame->count; ++i)
      for (int k = 0; k < 3; ++k) centroid[k] += frame->columns[std::size_t(k)].values[i] / double(frame->count);
    const auto acc = sdf->getConstAccessor();
    EXPECT_LT(acc.getValue(sdf->transform().worldToIndexCellCentered(centroid)), 0.0f);
    EXPECT_GT(acc.getValue(sdf->transform().worldToIndexCellCentered(centroid + openvdb::Vec3d(0, 0, 5))), 0.0f);
  }
  RenderOptions render;
  render.cache = dir;
  render.frames = "2";
  render.overrides.width = 64;
  render.overrides.height = 36;
  auto rendered = renderCache(render);
  ASSERT_TRUE(rendered.ok()) << rendered.error().message;
  EXPECT_TRUE(fs::exists(dir + "/preview/frame_0002.png"));
}

}  // namespace
}  // namespace molten
