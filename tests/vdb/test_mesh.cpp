// Surface meshing against known answers: a lattice ball of particles meshes to one closed,
// consistently oriented sphere-like surface whose enclosed volume matches the ball's, with
// vertex attributes that are finite and within the particles' range.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <numbers>

#include "io/atomic_file.h"
#include "io/mesh_ply.h"
#include "pipeline/mesh_cache.h"
#include "pipeline/run.h"
#include "scene/scene.h"
#include "vdb_fixtures.h"

namespace molten {
namespace {

constexpr double kBallRadius = 0.5, kSpacing = 0.05;  // m: ~4200 particles, 10 spacings across a radius

const SurfaceMesh& ballMesh() {
  static const SurfaceMesh mesh = [] {
    auto m = meshFrame(testing::latticeBall(kBallRadius, kSpacing), SurfaceSettings{.spacing = kSpacing});
    EXPECT_TRUE(m.ok()) << (m.ok() ? "" : m.error().message);
    return m.ok() ? m.value() : SurfaceMesh{};
  }();
  return mesh;
}

TEST(Mesh, BallIsClosedOrientedTwoManifold) {
  const SurfaceTriangles& g = ballMesh().geometry;
  ASSERT_GT(g.triangles.size(), 1000u);
  const EdgeCheck e = checkEdges(g);
  EXPECT_EQ(e.nonManifold, 0u) << "edges not shared by exactly two faces";
  EXPECT_EQ(e.misoriented, 0u) << "neighbouring faces wound inconsistently";
  // Euler characteristic V - E + F = 2: one closed surface of genus 0 (a sphere, no handles).
  const long chi = long(g.vertices.size()) - long(e.edges) + long(g.triangles.size());
  EXPECT_EQ(chi, 2);
}

TEST(Mesh, BallVolumeWithinTenPercentAndFacesOutward) {
  const double ball = 4.0 / 3.0 * std::numbers::pi * std::pow(kBallRadius, 3);
  const double volume = enclosedVolume(ballMesh().geometry);  // > 0 only if the faces point outwards
  std::printf("ball of %zu particles: %zu vertices, %zu triangles, enclosed volume / ball volume = %.4f\n",
              testing::latticeBall(kBallRadius, kSpacing).count, ballMesh().geometry.vertices.size(),
              ballMesh().geometry.triangles.size(), volume / ball);
  EXPECT_NEAR(volume / ball, 1.0, 0.10) << "enclosed " << volume << " m^3, ball " << ball << " m^3";
}

TEST(Mesh, BallVerticesLieNearTheBallSurface) {
  const SurfaceTriangles& g = ballMesh().geometry;
  for (const auto& v : g.vertices) {
    const double r = std::sqrt(double(v[0]) * v[0] + double(v[1]) * v[1] + double(v[2]) * v[2]);
    ASSERT_NEAR(r, kBallRadius, kSpacing) << "vertex off the ball surface by more than a spacing";
  }
}

TEST(Mesh, VertexAttributesAreFiniteAndWithinTheParticlesRange) {
  const ParticleFrame particles = testing::latticeBall(kBallRadius, kSpacing);
  const SurfaceMesh& mesh = ballMesh();
  std::vector<std::string> names;
  for (const PlyColumn& c : mesh.vertexAttributes) names.push_back(c.name);
  EXPECT_EQ(names, (std::vector<std::string>{"vx", "vy", "vz", "age", "temperature"}));
  for (const PlyColumn& c : mesh.vertexAttributes) {
    const auto& src = particles.column(c.name)->values;
    const auto [lo, hi] = std::minmax_element(src.begin(), src.end());
    ASSERT_EQ(c.values.size(), mesh.geometry.vertices.size());
    for (float v : c.values) {
      ASSERT_TRUE(std::isfinite(v)) << c.name;
      ASSERT_GE(v, *lo) << c.name;
      ASSERT_LE(v, *hi) << c.name;
    }
  }
  // The fields are smooth, so the samples follow them: temperature = 1300 + 200 z / R at the
  // vertex to within the kernel's reach (2 radii = 0.15 m -> 60 K).
  const PlyColumn& t = mesh.vertexAttributes[4];
  for (std::size_t i = 0; i < t.values.size(); ++i)
    ASSERT_NEAR(t.values[i], 1300.0 + 200.0 * mesh.geometry.vertices[i][2] / kBallRadius, 60.0);
}

TEST(Mesh, PlyFileHasTheHeaderAndSizeOfItsElements) {
  const SurfaceMesh& mesh = ballMesh();
  const std::string path = (std::filesystem::temp_directory_path() / "molten_test_surface.ply").string();
  ASSERT_TRUE(writeMeshPly(path, mesh).ok());
  const std::string bytes = readFileBytes(path).value();
  const std::size_t end = bytes.find("end_header\n");
  ASSERT_NE(end, std::string::npos);
  const std::string header = bytes.substr(0, end);
  const std::size_t V = mesh.geometry.vertices.size(), F = mesh.geometry.triangles.size();
  EXPECT_NE(header.find("element vertex " + std::to_string(V) + "\n"), std::string::npos);
  EXPECT_NE(header.find("element face " + std::to_string(F) + "\n"), std::string::npos);
  EXPECT_NE(header.find("property float vx\n"), std::string::npos);
  EXPECT_EQ(bytes.size(), end + 11 + V * 4 * (3 + 5) + F * 13);
  std::filesystem::remove(path);
}

TEST(Mesh, RadiusBelowOneAndAHalfVoxelsIsAnError) {
  auto p = resolveSurface({.spacing = 0.05, .radius = 0.02, .voxel = 0.02});
  ASSERT_FALSE(p.ok());
  EXPECT_NE(p.error().message.find("--radius"), std::string::npos) << p.error().message;
  EXPECT_FALSE(resolveSurface({.spacing = 0.0}).ok());
}

TEST(Mesh, VoxelsFarFinerThanTheSpacingOrSpheresOfManyVoxelsAreErrors) {
  // --voxel 1e-9 reached OpenVDB, whose transform threw out of molten mesh (abort).
  auto fine = resolveSurface({.spacing = 0.05, .voxel = 1e-9});
  ASSERT_FALSE(fine.ok());
  EXPECT_NE(fine.error().message.find("finer than 1/16 of the particle spacing (0.05 m)"), std::string::npos)
      << fine.error().message;
  EXPECT_TRUE(resolveSurface({.spacing = 0.05, .voxel = 0.05 / 16.0}).ok());
  auto wide = resolveSurface({.spacing = 0.05, .radius = 10.0});
  ASSERT_FALSE(wide.ok());
  EXPECT_NE(wide.error().message.find("is over 64 voxels"), std::string::npos) << wide.error().message;
}

TEST(Mesh, NoParticlesGiveAnEmptyMesh) {
  auto m = meshFrame(ParticleFrame{}, SurfaceSettings{.spacing = kSpacing});
  ASSERT_TRUE(m.ok());
  EXPECT_TRUE(m->geometry.triangles.empty());
}

TEST(Mesh, TwoDimensionalCacheIsRefusedWithItsName) {
  const std::string dir = (std::filesystem::temp_directory_path() / "molten_test_mesh_2d").string();
  auto scene = loadScene(std::string(MOLTEN_SOURCE_DIR) + "/scenes/splash_2d.json", {"time.frames=1"});
  ASSERT_TRUE(scene.ok()) << scene.error().message;
  RunOptions run;
  run.outputDirectory = dir;
  run.overwrite = true;  // the cache of an earlier test run
  ASSERT_TRUE(runScene(scene.value(), run, nullptr).ok());
  MeshOptions options;
  options.cache = dir;
  auto meshed = meshCache(options);
  ASSERT_FALSE(meshed.ok());
  EXPECT_NE(meshed.error().message.find(dir), std::string::npos) << meshed.error().message;
  EXPECT_NE(meshed.error().message.find("2D"), std::string::npos) << meshed.error().message;
  options.cache = dir + "/missing";
  EXPECT_FALSE(meshCache(options).ok());
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace molten
