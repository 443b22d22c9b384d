// Damaged cache files: a PLY frame (molten render, mesh, probe, the Python module) and a
// checkpoint (--resume) that were cut, bit-flipped or edited give an error naming the file, or
// load; they never crash, throw or allocate what the file does not hold.
#include <gtest/gtest.h>
#include <unistd.h>
#include <zlib.h>

#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <random>

#include <fmt/format.h>

#include "io/atomic_file.h"
#include "io/ply.h"
#include "scene/scene.h"
#include "sim/simulation.h"

namespace molten {
namespace {
namespace fs = std::filesystem;

fs::path scratchFile(const std::string& name) {
  return fs::temp_directory_path() / fmt::format("molten_corrupt_{}_{}", ::getpid(), name);
}

void writeBytes(const fs::path& p, const std::string& bytes) {
  std::ofstream(p, std::ios::binary).write(bytes.data(), std::streamsize(bytes.size()));
}

template <class T>
std::string rawBytes(const T& v) {
  return std::string(reinterpret_cast<const char*>(&v), sizeof(T));
}

/// readPly of the bytes: an error names the file; a frame has every column at its count.
::testing::AssertionResult readsOrRefuses(const std::string& bytes, const fs::path& file) {
  writeBytes(file, bytes);
  try {
    const Result<ParticleFrame> f = readPly(file.string());
    if (!f) {
      if (f.error().message.rfind(file.string() + ": ", 0) != 0)
        return ::testing::AssertionFailure() << "error without the file name: " << f.error().message;
      return ::testing::AssertionSuccess();
    }
    for (const PlyColumn& c : f.value().columns)
      if ((c.integer ? c.ids.size() : c.values.size()) != f.value().count)
        return ::testing::AssertionFailure() << "column " << c.name << " is not at the frame's count";
    return ::testing::AssertionSuccess();
  } catch (const std::exception& e) {
    return ::testing::AssertionFailure() << "exception: " << e.what();
  }
}

TEST(CorruptPly, EveryScalarTypeOfTheSpecIsRead) {
  std::string b =
      "ply\nformat binary_little_endian 1.0\nelement vertex 2\nproperty char a\nproperty uchar b\n"
      "property short c\nproperty ushort d\nproperty int e\nproperty uint f\nproperty float g\n"
      "property double h\nproperty int8 i\nproperty uint16 j\nend_header\n";
  for (int row = 0; row < 2; ++row) {
    const int s = row == 0 ? 1 : -1;
    b += rawBytes(std::int8_t(-3 * s)) + rawBytes(std::uint8_t(200)) + rawBytes(std::int16_t(-300 * s)) +
         rawBytes(std::uint16_t(60000)) + rawBytes(std::int32_t(-70000 * s)) + rawBytes(std::uint32_t(4000000000u)) +
         rawBytes(1.5f * float(s)) + rawBytes(-2.25 * s) + rawBytes(std::int8_t(7)) + rawBytes(std::uint16_t(9));
  }
  const fs::path file = scratchFile("types.ply");
  writeBytes(file, b);
  const Result<ParticleFrame> f = readPly(file.string());
  ASSERT_TRUE(f) << f.error().message;
  ASSERT_EQ(f.value().count, 2u);
  const auto id = [&](const char* name, int row) { return std::int64_t(std::int32_t(f.value().column(name)->ids[row])); };
  EXPECT_EQ(id("a", 0), -3);
  EXPECT_EQ(id("a", 1), 3);
  EXPECT_EQ(f.value().column("b")->ids[1], 200u);
  EXPECT_EQ(id("c", 0), -300);
  EXPECT_EQ(f.value().column("d")->ids[0], 60000u);
  EXPECT_EQ(id("e", 1), 70000);
  EXPECT_EQ(f.value().column("f")->ids[0], 4000000000u);
  EXPECT_EQ(f.value().column("g")->values[1], -1.5f);
  EXPECT_EQ(f.value().column("h")->values[0], -2.25f);
  EXPECT_EQ(f.value().column("i")->ids[1], 7u);
  EXPECT_EQ(f.value().column("j")->ids[1], 9u);
  fs::remove(file);
}

TEST(CorruptPly, DamagedHeadersAreErrorsThatSayWhat) {
  const std::string head = "ply\nformat binary_little_endian 1.0\n";
  const std::string row = rawBytes(1.0f) + rawBytes(2.0f);
  const std::pair<std::string, std::string> cases[] = {
      {head + "element vertex 1000000000000000\nproperty float x\nproperty float y\nend_header\n" + row,
       "the header declares 1000000000000000 vertices of 8 bytes, the file holds 8 bytes"},
      {head + "element vertex 2\nproperty float x\nproperty float y\nend_header\n" + row, "truncated data"},
      {head + "element vertex 1\nproperty int64 x\nend_header\n" + row, "property \"x\" has an unknown type \"int64\""},
      {head + "element face 1\nproperty float n\nelement vertex 1\nproperty float x\nend_header\n" + row,
       "the vertex element must come first"},
      {head + "element vertex x\nend_header\n", "bad element line"},
      {head + "element vertex 1\nproperty float x\n", "no end_header"},
      {"ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nend_header\n1\n", "only binary_little_endian"},
  };
  const fs::path file = scratchFile("header.ply");
  for (const auto& [bytes, needle] : cases) {
    writeBytes(file, bytes);
    const Result<ParticleFrame> f = readPly(file.string());
    ASSERT_FALSE(f) << needle;
    EXPECT_NE(f.error().message.find(needle), std::string::npos) << f.error().message;
    EXPECT_EQ(f.error().message.rfind(file.string() + ": ", 0), 0u) << f.error().message;
  }
  fs::remove(file);
}

/// A cache frame of a small thermal run (temperature and the curves' attributes as columns).
std::string realFrame(const fs::path& file) {
  auto scene = loadScene(std::string(MOLTEN_SOURCE_DIR) + "/scenes/lava_flow.json", {"time.frames=12"});
  EXPECT_TRUE(scene) << scene.error().message;
  Simulation<3> sim(scene.value());
  for (int k = 0; k < 12; ++k) sim.advanceFrame();
  EXPECT_GT(sim.particles().size(), 100u);
  EXPECT_TRUE(writePly(file.string(), frameFromParticles(sim.particles())));
  return readFileBytes(file.string()).value();
}

TEST(CorruptPly, MutatedFramesLoadOrAreRefusedNeverCrash) {
  const fs::path file = scratchFile("frame.ply");
  const std::string good = realFrame(file);
  const std::size_t header = good.find("end_header\n") + 11;
  ASSERT_GT(header, 11u);
  std::mt19937 rng(19);
  const auto below = [&](std::size_t n) { return std::size_t(rng() % std::max<std::size_t>(n, 1)); };
  int refused = 0;
  for (int m = 0; m < 400; ++m) {
    std::string b = good;
    switch (m % 4) {
      case 0:  // flips in the header
        for (int k = 0; k < 3; ++k) b[below(header)] ^= char(1 << below(8));
        break;
      case 1:  // cut anywhere
        b.resize(below(b.size()));
        break;
      case 2: {  // a digit of the header replaced (the vertex count above all)
        const std::size_t at = good.find("element vertex ") + 15 + below(4);
        b[at] = char('0' + below(10));
        if (below(2)) b.insert(at, std::string(below(12) + 1, char('0' + below(10))));
        break;
      }
      default:  // flips in the data
        for (int k = 0; k < 16; ++k) b[header + below(b.size() - header)] ^= char(1 << below(8));
    }
    ASSERT_TRUE(readsOrRefuses(b, file)) << "mutant " << m;
    writeBytes(file, b);
    refused += !readPly(file.string());
  }
  std::printf("  %d of 400 mutated frames refused\n", refused);
  // The data flips load (a PLY has no checksum); the cuts and most header edits do not.
  EXPECT_GT(refused, 150);
  EXPECT_LT(refused, 350);
  fs::remove(file);
}

std::uint32_t crcOf(std::string_view b) {
  return std::uint32_t(crc32(crc32(0L, Z_NULL, 0), reinterpret_cast<const Bytef*>(b.data()), uInt(b.size())));
}

/// The bytes with their trailing CRC-32 made to match again: the damage reaches the parser.
std::string resealed(std::string b) {
  if (b.size() < 4) return b;
  b.resize(b.size() - 4);
  return b + rawBytes(crcOf(b));
}

TEST(CorruptCheckpoint, ResealedDamageIsRefusedOrLoadsAndStepsFinitely) {
  // SPH + thermal + a vent on a DEM: the checkpoint with the most sections (attributes, emitters,
  // colliders, the model's walls and warm starts).
  auto scene = loadScene(std::string(MOLTEN_SOURCE_DIR) + "/scenes/volcano_lava_sph.json",
                         {"particle_spacing=0.04", "time.frames=30"});
  ASSERT_TRUE(scene) << scene.error().message;
  Simulation<3> sim(scene.value());
  for (int k = 0; k < 30; ++k) sim.advanceFrame();
  ASSERT_GT(sim.particles().size(), 200u);
  const std::string good = sim.saveCheckpoint();
  std::mt19937 rng(7);
  const auto below = [&](std::size_t n) { return std::size_t(rng() % std::max<std::size_t>(n, 1)); };
  const std::uint64_t words[] = {0, 1, 0xffffffffull, 0x100000000ull, ~0ull, 0x7ff0000000000000ull /* inf */,
                                 0x7ff8000000000000ull /* NaN */, 0x7fefffffffffffffull /* 1.8e308 */};
  int loaded = 0;
  for (int m = 0; m < 240; ++m) {
    std::string b = good.substr(0, good.size() - 4);
    if (m % 3 == 0) {
      b.resize(12 + below(b.size() - 12));  // cut after the version
    } else if (m % 3 == 1) {
      for (int k = 0; k < 4; ++k) b[12 + below(b.size() - 12)] ^= char(1 << below(8));
    } else {
      const std::size_t at = 12 + 8 * below((b.size() - 20) / 8);
      std::memcpy(b.data() + at, &words[below(std::size(words))], 8);
    }
    b = resealed(b + "0000");
    Simulation<3> back(scene.value());
    Status s = okStatus();
    ASSERT_NO_THROW(s = back.loadCheckpoint(b, "checkpoint.bin")) << "mutant " << m;
    if (!s) {
      EXPECT_EQ(s.error().message.rfind("checkpoint.bin: not a usable checkpoint (", 0), 0u) << s.error().message;
      continue;
    }
    ++loaded;
    // What loads is a state the run can go on from: positions and velocities finite.
    for (const Vec<3>& x : back.particles().positions())
      for (int c = 0; c < 3; ++c) ASSERT_TRUE(std::isfinite(x[c])) << "mutant " << m;
    for (const Vec<3>& v : back.particles().velocities())
      for (int c = 0; c < 3; ++c) ASSERT_TRUE(std::isfinite(v[c])) << "mutant " << m;
    ASSERT_NO_THROW(back.advanceFrame()) << "mutant " << m;
  }
  std::printf("  %d of 240 resealed checkpoints loaded\n", loaded);
  EXPECT_GT(loaded, 10);  // flips in values the parser cannot judge (a temperature, a warm start)
  EXPECT_LT(loaded, 200);
}

}  // namespace
}  // namespace molten
