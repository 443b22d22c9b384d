// Mesh colliders: exact point-triangle distance, the signed distance grid of a cube mesh against
// the analytic box distance, and the OBJ / PLY readers with their errors.
#include <gtest/gtest.h>

#include <limits>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <random>

#include "core/collider.h"
#include "core/sdf_grid.h"
#include "scene/mesh_loader.h"

namespace molten {
namespace {

const std::filesystem::path kTmp = std::filesystem::temp_directory_path() / "molten_test_mesh";

std::string writeFile(const std::string& name, const std::string& text) {
  std::filesystem::create_directories(kTmp);
  const std::string path = (kTmp / name).string();
  std::ofstream(path, std::ios::binary) << text;
  return path;
}

/// Axis-aligned box [-h, h]^3 + c as 12 outward-wound triangles.
TriangleMesh boxMesh(Vec3 c, Vec3 h) {
  TriangleMesh m;
  for (int k = 0; k < 8; ++k)
    m.vertices.push_back(c + Vec3{{(k & 1 ? h[0] : -h[0]), (k & 2 ? h[1] : -h[1]), (k & 4 ? h[2] : -h[2])}});
  const std::uint32_t q[6][4] = {{0, 2, 3, 1}, {4, 5, 7, 6}, {0, 1, 5, 4}, {2, 6, 7, 3}, {0, 4, 6, 2}, {1, 3, 7, 5}};
  for (const auto& f : q) {
    m.triangles.push_back({f[0], f[1], f[2]});
    m.triangles.push_back({f[0], f[2], f[3]});
  }
  return m;
}

std::string boxObj() {
  std::string s = "# unit cube\no cube\n";
  const TriangleMesh m = boxMesh(Vec3{}, Vec3{{0.5, 0.5, 0.5}});
  for (const Vec3& v : m.vertices) s += "v " + std::to_string(v[0]) + " " + std::to_string(v[1]) + " " + std::to_string(v[2]) + "\n";
  for (int f = 0; f < 12; f += 2)  // as quads, with texture/normal slots, to exercise the fan split
    s += "f " + std::to_string(m.triangles[f][0] + 1) + "/1/1 " + std::to_string(m.triangles[f][1] + 1) + "//1 " +
         std::to_string(m.triangles[f][2] + 1) + " " + std::to_string(m.triangles[f + 1][2] + 1) + "\n";
  return s;
}

TEST(PointTriangle, DistanceInEveryVoronoiRegion) {
  const Vec3 a{{0, 0, 0}}, b{{1, 0, 0}}, c{{0, 1, 0}};
  EXPECT_NEAR(pointTriangleDistanceSquared(Vec3{{0.2, 0.2, 0.7}}, a, b, c), 0.49, 1e-12);       // face
  EXPECT_NEAR(pointTriangleDistanceSquared(Vec3{{0.5, -0.3, 0.4}}, a, b, c), 0.09 + 0.16, 1e-12);  // edge ab
  EXPECT_NEAR(pointTriangleDistanceSquared(Vec3{{1, 1, 0}}, a, b, c), 0.5, 1e-12);                // edge bc
  EXPECT_NEAR(pointTriangleDistanceSquared(Vec3{{-1, -2, 2}}, a, b, c), 9.0, 1e-12);              // vertex a
  EXPECT_NEAR(pointTriangleDistanceSquared(Vec3{{3, -1, 0}}, a, b, c), 5.0, 1e-12);               // vertex b
  EXPECT_NEAR(pointTriangleDistanceSquared(Vec3{{-0.5, 0.5, 0}}, a, b, c), 0.25, 1e-12);          // edge ca
}

TEST(PointTriangle, SolidAnglesOfAClosedMeshSumToFourPiInside) {
  const TriangleMesh m = boxMesh(Vec3{}, Vec3{{1, 2, 3}});
  double inside = 0.0, outside = 0.0;
  for (const auto& t : m.triangles) {
    inside += triangleSolidAngle(Vec3{{0.3, -1.0, 2.5}}, m.vertices[t[0]], m.vertices[t[1]], m.vertices[t[2]]);
    outside += triangleSolidAngle(Vec3{{3, 0, 0}}, m.vertices[t[0]], m.vertices[t[1]], m.vertices[t[2]]);
  }
  EXPECT_NEAR(inside, 4.0 * M_PI, 1e-9);
  EXPECT_NEAR(outside, 0.0, 1e-9);
}

// Must-show 1: the SDF of a mesh cube matches the analytic box distance within half a voxel.
TEST(MeshSdf, CubeMatchesAnalyticBoxDistanceWithinHalfAVoxel) {
  const Vec3 c{{0.1, -0.2, 0.3}}, h{{0.5, 0.3, 0.4}};
  const double voxel = 0.05;
  const SdfGrid g = SdfGrid::fromMesh(boxMesh(c, h), voxel, 0.2);
  Collider<3> box;
  box.shape = ColliderShape::Box;
  box.point = c;
  box.halfExtents = h;
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  double worst = 0.0;
  for (int n = 0; n < 20000; ++n) {
    const Vec3 x = c + Vec3{{u(rng) * 0.7, u(rng) * 0.5, u(rng) * 0.6}};
    worst = std::max(worst, std::abs(g.distance(x) - box.solidDistance(x)));
  }
  std::printf("mesh cube SDF: worst |error| %.5f m over 20000 points (voxel %.3f m)\n", worst, voxel);
  EXPECT_LT(worst, 0.5 * voxel);
  // Far outside the grid the added box distance keeps it a bound that grows at the right rate.
  const Vec3 far = c + Vec3{{3.0, 0.0, 0.0}};
  EXPECT_NEAR(g.distance(far), box.solidDistance(far), 0.5 * voxel);
  // The normal of the sampled field points out of the nearest face.
  const Vec3 n = g.gradient(c + Vec3{{0.0, 0.0, 0.45}});
  EXPECT_GT(n[2] / norm(n), 0.99);
}

TEST(MeshSdf, ANanPointGivesANanDistanceNotAnIndexFromNan) {
  // A diverged particle (NaN) meets the colliders once before the step reports it: the lookup
  // reads a node of the grid (ASan checks), and NaN goes on to the caller.
  const SdfGrid g = SdfGrid::fromMesh(boxMesh(Vec3{}, Vec3{{0.5, 0.5, 0.5}}), 0.05, 0.2);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  EXPECT_TRUE(std::isnan(g.distance(Vec3{{nan, 0.0, 0.0}})));
  EXPECT_TRUE(std::isnan(g.distance(Vec3{{0.0, 0.0, nan}})));
  EXPECT_TRUE(std::isnan(g.gradient(Vec3{{0.0, nan, 0.0}})[1]));
}

TEST(MeshSdf, MeshColliderUsesTheGridAndFollowsItsPose) {
  Collider<3> m;
  m.shape = ColliderShape::Mesh;
  m.mesh = std::make_shared<SdfGrid>(SdfGrid::fromMesh(boxMesh(Vec3{}, Vec3{{0.5, 0.5, 0.5}}), 0.05, 0.2));
  EXPECT_NEAR(m.distance(Vec3{{0.0, 0.0, 0.7}}), 0.2, 0.025);
  EXPECT_LT(m.distance(Vec3{{0.0, 0.0, 0.0}}), -0.45);
  m.inside = true;  // container: fluid kept inside
  EXPECT_GT(m.distance(Vec3{{0.0, 0.0, 0.0}}), 0.45);
  m.inside = false;
  m.motion.keys = {ColliderKey{0.0, Vec3{{0, 0, 0}}, Vec3{}}, ColliderKey{1.0, Vec3{{0, 0, 2}}, Vec3{}}};
  m.advance(0.0);
  m.advance(0.5);  // halfway: lifted by 1
  EXPECT_NEAR(m.distance(Vec3{{0.0, 0.0, 1.0}}), -0.5, 0.025);
  EXPECT_NEAR(m.velocity[2], 2.0, 1e-12);
}

TEST(MeshLoader, ObjAsciiAndBinaryPlyGiveTheSameCube) {
  const Result<TriangleMesh> obj = loadMesh(writeFile("cube.obj", boxObj()));
  ASSERT_TRUE(obj.ok()) << obj.error().message;
  EXPECT_EQ(obj->vertices.size(), 8u);
  EXPECT_EQ(obj->triangles.size(), 12u);
  const TriangleMesh m = boxMesh(Vec3{}, Vec3{{0.5, 0.5, 0.5}});
  std::string head = "ply\nformat {}\ncomment test\nelement vertex 8\nproperty float x\nproperty float y\n"
                     "property float z\nproperty uchar red\nelement face 12\nproperty list uchar int vertex_indices\nend_header\n";
  std::string ascii = head, binary = head;
  ascii.replace(ascii.find("{}"), 2, "ascii 1.0");
  binary.replace(binary.find("{}"), 2, "binary_little_endian 1.0");
  for (const Vec3& v : m.vertices) {
    ascii += std::to_string(v[0]) + " " + std::to_string(v[1]) + " " + std::to_string(v[2]) + " 255\n";
    for (int k = 0; k < 3; ++k) {
      const float f = float(v[k]);
      binary.append(reinterpret_cast<const char*>(&f), 4);
    }
    binary.push_back(char(255));
  }
  for (const auto& t : m.triangles) {
    ascii += "3 " + std::to_string(t[0]) + " " + std::to_string(t[1]) + " " + std::to_string(t[2]) + "\n";
    binary.push_back(char(3));
    for (std::uint32_t i : t) {
      const std::int32_t v = std::int32_t(i);
      binary.append(reinterpret_cast<const char*>(&v), 4);
    }
  }
  for (const std::string& file : {writeFile("cube_ascii.ply", ascii), writeFile("cube_bin.ply", binary)}) {
    const Result<TriangleMesh> ply = loadMesh(file);
    ASSERT_TRUE(ply.ok()) << ply.error().message;
    ASSERT_EQ(ply->triangles.size(), 12u) << file;
    for (std::size_t v = 0; v < 8; ++v) EXPECT_EQ(ply->vertices[v], m.vertices[v]) << file;
  }
}

// Must-show 3 (meshes): missing, malformed and degenerate files give errors naming the file.
TEST(MeshLoader, BadFilesGiveErrorsNamingTheFileAndLine) {
  struct Case {
    std::string name, text, needle;
  };
  const std::vector<Case> cases = {
      {"bad_vertex.obj", "v 0 0 0\nv 1 x 0\n", "bad_vertex.obj:2: a vertex needs x y z"},
      {"bad_index.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 q\n", "bad_index.obj:4: bad face index 'q'"},
      {"range.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 9\n", "face index 9 out of range"},
      {"empty.obj", "# nothing\nv 0 0 0\n", "degenerate mesh: no faces"},
      {"flat.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 1 1 0\nf 1 2 3\nf 2 4 3\n", "flat (no thickness along z)"},
      {"zero_area.obj", "v 0 0 0\nv 1 0 0\nv 2 0 0\nf 1 2 3\n", "every face has zero area"},
      {"big_endian.ply", "ply\nformat binary_big_endian 1.0\nend_header\n", "big_endian.ply:2: unsupported PLY format"},
      {"truncated.ply", "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\n"
                        "end_header\n0 0 0\n1 0\n", "truncated PLY data in element 'vertex' record 1"},
      {"mesh.stl", "solid x\n", "unknown mesh format '.stl'"},
      {"open_box.obj", "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv 0 0 1\nv 1 0 1\nv 1 1 1\nv 0 1 1\nf 1 3 2\nf 1 4 3\nf 1 2 6\nf 1 6 5\nf 2 3 7\nf 2 7 6\nf 3 4 8\nf 3 8 7\nf 4 1 5\nf 4 5 8\n",
       "open mesh: 4 edges belong to one face only"},
  };
  for (const Case& c : cases) {
    const std::string file = writeFile(c.name, c.text);
    const Result<TriangleMesh> m = loadMesh(file);
    ASSERT_FALSE(m.ok()) << c.name;
    EXPECT_NE(m.error().message.find(file), std::string::npos) << m.error().message;
    EXPECT_NE(m.error().message.find(c.needle), std::string::npos) << m.error().message;
  }
  // Closed once its vertices are welded by position: a cube whose top face has its own copies of
  // four vertices (as exporters write split normals) is accepted.
  const std::string split = writeFile("split_cube.obj", "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv 0 0 1\nv 1 0 1\nv 1 1 1\nv 0 1 1\nv 0 0 1\nv 1 0 1\nv 1 1 1\nv 0 1 1\nf 1 3 2\nf 1 4 3\nf 1 2 6\nf 1 6 5\nf 2 3 7\nf 2 7 6\nf 3 4 8\nf 3 8 7\nf 4 1 5\nf 4 5 8\nf 9 10 11\nf 9 11 12\n");
  const Result<TriangleMesh> welded = loadMesh(split);
  EXPECT_TRUE(welded.ok()) << welded.error().message;
  const Result<TriangleMesh> missing = loadMesh((kTmp / "nope.obj").string());
  ASSERT_FALSE(missing.ok());
  EXPECT_NE(missing.error().message.find("nope.obj: mesh file not found"), std::string::npos);
}

}  // namespace
}  // namespace molten
