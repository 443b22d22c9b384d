// `molten probe` on a hand-made cache with known positions: the front along an axis, radial about
// the first frame's centroid or a given centre, the quantile that ignores a stray particle, the
// CSV layout, and the errors for a missing cache or a bad option.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>

#include "io/atomic_file.h"
#include "io/ply.h"
#include "pipeline/probe.h"

namespace molten {
namespace {
namespace fs = std::filesystem;

/// A 3D cache: frame 1 is a row of 100 particles at x = 0, 0.01, ..., 0.99 (y = 0.2, z = 0.05);
/// frame 2 adds a stray particle at x = 5. One directory per test: ctest -j runs the tests that
/// use it in parallel processes (a shared one was removed under a running test).
std::string handMadeCache() {
  const fs::path dir = fs::temp_directory_path() /
                       (std::string("molten_probe_unit_") + ::testing::UnitTest::GetInstance()->current_test_info()->name());
  fs::remove_all(dir);
  fs::create_directories(dir);
  ParticleSet<3> p;
  for (int i = 0; i < 100; ++i) p.add(Vec3{{0.01 * i, 0.2, 0.05}}, Vec3{}, 1.0);
  EXPECT_TRUE(writePly((dir / "frame_0001.ply").string(), frameFromParticles(p)).ok());
  p.add(Vec3{{5.0, 0.2, 0.05}}, Vec3{}, 1.0);
  EXPECT_TRUE(writePly((dir / "frame_0002.ply").string(), frameFromParticles(p)).ok());
  const std::string manifest = R"({"dimension": 3, "fps": 10, "format": "ply", "frames_written": 2,
    "frames": [{"frame": 1, "time": 0.1, "file": "frame_0001.ply"}, {"frame": 2, "time": 0.25, "file": "frame_0002.ply"}]})";
  EXPECT_TRUE(writeFileAtomic((dir / "manifest.json").string(), manifest).ok());
  return dir.string();
}

TEST(Probe, NearestRankQuantile) {
  std::vector<double> v{5, 1, 4, 2, 3};
  EXPECT_EQ(nearestRankQuantile(v, 1.0), 5.0);
  EXPECT_EQ(nearestRankQuantile(v, 0.8), 4.0);  // ceil(0.8 * 5) = 4th smallest
  EXPECT_EQ(nearestRankQuantile(v, 0.01), 1.0);
  std::vector<double> none;
  EXPECT_TRUE(std::isnan(nearestRankQuantile(none, 0.5)));
}

TEST(Probe, FrontAlongAnAxisWithAndWithoutTheStray) {
  ProbeOptions o;
  o.cache = handMadeCache();
  auto max = probeCache(o);
  ASSERT_TRUE(max) << max.error().message;
  ASSERT_EQ(max->rows.size(), 2u);
  EXPECT_EQ(max->rows[0].frame, 1);
  EXPECT_DOUBLE_EQ(max->rows[0].time, 0.1);
  EXPECT_DOUBLE_EQ(max->rows[1].time, 0.25);
  EXPECT_EQ(max->rows[0].particles, 100u);
  EXPECT_EQ(max->rows[1].particles, 101u);
  EXPECT_NEAR(max->rows[0].front, 0.99, 1e-6);  // PLY stores float32
  EXPECT_NEAR(max->rows[1].front, 5.0, 1e-6);
  o.quantile = 0.99;  // 101 values: the 100th smallest, the stray ignored
  auto q = probeCache(o);
  ASSERT_TRUE(q) << q.error().message;
  EXPECT_NEAR(q->rows[1].front, 0.99, 1e-6);
  EXPECT_NEAR(q->rows[0].front, 0.98, 1e-6);  // 100 values: the 99th
  o.quantile = 1.0;
  o.axis = 2;
  auto z = probeCache(o);
  ASSERT_TRUE(z) << z.error().message;
  EXPECT_NEAR(z->rows[0].front, 0.05, 1e-6);
}

TEST(Probe, RadialAboutTheFirstFrameCentroidOrAGivenCentre) {
  ProbeOptions o;
  o.cache = handMadeCache();
  o.radial = true;
  auto r = probeCache(o);
  ASSERT_TRUE(r) << r.error().message;
  EXPECT_NEAR(r->center[0], 0.495, 1e-6);  // frame 1's centroid, kept for frame 2
  EXPECT_NEAR(r->center[1], 0.2, 1e-6);
  EXPECT_NEAR(r->rows[0].front, 0.495, 1e-6);
  EXPECT_NEAR(r->rows[1].front, 5.0 - 0.495, 1e-6);
  o.center = {0.0, 0.0, 7.0};  // the vertical component does not count
  auto c = probeCache(o);
  ASSERT_TRUE(c) << c.error().message;
  EXPECT_NEAR(c->rows[0].front, std::hypot(0.99, 0.2), 1e-6);
  const std::string csv = formatProbe(c.value(), o, true);
  EXPECT_EQ(csv.substr(0, csv.find('\n')), "frame,time_s,particles,front_r_m");
  EXPECT_NE(csv.find("\n2,0.25,101,"), std::string::npos) << csv;
  const std::string table = formatProbe(c.value(), o, false);
  EXPECT_NE(table.find("     2     0.2500        101      5.00400"), std::string::npos) << table;
}

TEST(Probe, ErrorsNameTheDirectoryOrTheOption) {
  ProbeOptions o;
  o.cache = (fs::temp_directory_path() / "molten_probe_missing").string();
  fs::remove_all(o.cache);
  auto missing = probeCache(o);
  ASSERT_FALSE(missing);
  EXPECT_NE(missing.error().message.find(o.cache + ": no such cache directory"), std::string::npos);
  fs::create_directories(o.cache);
  auto empty = probeCache(o);
  ASSERT_FALSE(empty);
  EXPECT_NE(empty.error().message.find("no manifest.json"), std::string::npos) << empty.error().message;
  o.cache = handMadeCache();
  o.quantile = 0.0;
  auto q = probeCache(o);
  ASSERT_FALSE(q);
  EXPECT_NE(q.error().message.find("--quantile"), std::string::npos);
  o.quantile = 1.0;
  o.radial = true;
  o.center = {1.0};
  auto centre = probeCache(o);
  ASSERT_FALSE(centre);
  EXPECT_NE(centre.error().message.find("--center: give 2 or 3 numbers"), std::string::npos) << centre.error().message;
  fs::remove(fs::path(o.cache) / "frame_0002.ply");
  o.center.clear();
  auto gone = probeCache(o);
  ASSERT_FALSE(gone);
  EXPECT_NE(gone.error().message.find("frame_0002.ply"), std::string::npos) << gone.error().message;
}

}  // namespace
}  // namespace molten
