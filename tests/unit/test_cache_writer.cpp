// Checkpoints every N frames and the background frame writer: which frames get a checkpoint, a
// resume from a checkpoint older than the last frame rewrites the later frames byte for byte, and
// a failed write stops the run keeping what is on disk.
#include <gtest/gtest.h>
#include <unistd.h>

#include <atomic>
#include <cstring>
#include <filesystem>
#include <fstream>

#include "io/atomic_file.h"
#include "io/strict_json.h"
#include "pipeline/cache_writer.h"
#include "pipeline/run.h"
#include "sim/simulation.h"

namespace molten {
namespace {
namespace fs = std::filesystem;

std::string bytes(const fs::path& p) { return readFileBytes(p.string()).value(); }

/// The frame a checkpoint file holds (magic 8, version 4, dimension 4, time 8, then frame).
int checkpointFrame(const fs::path& dir) {
  const std::string b = bytes(dir / "checkpoint.bin");
  std::int32_t frame = -1;
  if (b.size() >= 28) std::memcpy(&frame, b.data() + 24, sizeof(frame));
  return frame;
}

Scene goo(std::vector<std::string> sets = {}) {
  sets.push_back("particle_spacing=0.1");  // 384 particles: fast frames
  auto scene = loadScene(std::string(MOLTEN_SOURCE_DIR) + "/scenes/goo_dam_break.json", sets);
  EXPECT_TRUE(scene.ok()) << (scene.ok() ? "" : scene.error().message);
  return scene.value();
}

struct Run {
  fs::path dir;
  int frames = 6;
  std::optional<int> every;
  bool resume = false;
  int stopAfter = 0;  // the progress sink raises the stop flag at this frame
};

Result<RunSummary> run(const Scene& scene, const Run& r) {
  RunOptions o;
  o.outputDirectory = r.dir.string();
  o.frames = r.frames;
  o.resume = r.resume;
  o.checkpointEvery = r.every;
  std::atomic<bool> stop{false};
  o.stop = &stop;
  return runScene(scene, o, [&](const RunProgress& p) {
    if (p.frame == r.stopAfter) stop = true;
  });
}

struct TempDir {
  fs::path path = fs::temp_directory_path() / ("molten_cache_writer_" + std::to_string(::getpid()));
  TempDir() { fs::remove_all(path); }
  ~TempDir() { fs::remove_all(path); }
};

std::vector<int> listedFrames(const fs::path& dir) {
  std::vector<int> out;
  const nlohmann::json manifest = readJsonFile((dir / "manifest.json").string());
  for (const auto& e : manifest["frames"]) out.push_back(e["frame"].get<int>());
  return out;
}

// The run streams its checkpoints to the file (no copy of the state in memory): the file must hold
// exactly the bytes of the in-memory checkpoint, for a model with solver state (SPH: boundary
// samples and warm starts, written through a counting pass) and one without (Clavet, with springs).
TEST(CheckpointStream, FileHoldsTheBytesOfTheInMemoryCheckpoint) {
  TempDir t;
  fs::create_directories(t.path);
  auto sph = loadScene(std::string(MOLTEN_SOURCE_DIR) + "/scenes/lava_dam_break_sph.json", {"particle_spacing=0.08"});
  ASSERT_TRUE(sph.ok()) << sph.error().message;
  for (const Scene& scene : {sph.value(), goo()}) {
    Simulation<3> sim(scene);
    sim.advanceFrame();
    const std::string file = (t.path / "streamed.bin").string();
    ASSERT_TRUE(sim.streamCheckpoint(file, "streamed").ok());
    const std::string memory = sim.saveCheckpoint();
    EXPECT_GT(memory.size(), 1000u);
    EXPECT_TRUE(bytes(file) == memory) << scene.name << ": " << bytes(file).size() << " bytes against " << memory.size();
    Simulation<3> back(scene);
    EXPECT_TRUE(back.loadCheckpoint(bytes(file), file).ok());
    EXPECT_EQ(back.particles().size(), sim.particles().size());
  }
  auto bad = Simulation<3>(goo()).streamCheckpoint((t.path / "no_such_dir" / "c.bin").string(), "the checkpoint");
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.error().message.find("the checkpoint: cannot write"), std::string::npos) << bad.error().message;
}

TEST(CheckpointSchedule, EveryNFramesAndAlwaysTheLast) {
  const CheckpointSchedule every3(3);
  std::vector<int> due;
  for (int f = 1; f <= 8; ++f)
    if (every3.due(f, f == 8)) due.push_back(f);
  EXPECT_EQ(due, (std::vector<int>{3, 6, 8}));
}

TEST(CheckpointSchedule, AutoKeepsCheckpointsWithinTheirShareOfTheRun) {
  CheckpointSchedule s(0);
  EXPECT_TRUE(s.due(1, false));  // nothing measured yet: the first frame measures the cost
  s.checkpointed(0.004);
  s.written(0.006);  // 10 ms a checkpoint: one per 0.4 s of run at kShare 2.5 %
  int checkpoints = 0;
  for (int f = 2; f <= 101; ++f) {  // 100 frames of 0.1 s
    s.ran(0.1);
    if (s.due(f, false)) {
      ++checkpoints;
      s.checkpointed(0.004);
      s.written(0.006);
    }
  }
  EXPECT_EQ(checkpoints, 25);
  EXPECT_LE(checkpoints * 0.01, CheckpointSchedule::kShare * 10.0 + 1e-12);
  EXPECT_TRUE(s.due(102, true));
}

TEST(CheckpointEvery, KeyIsAWholeNonNegativeNumberOfFrames) {
  EXPECT_EQ(goo().output.checkpointEvery, 0);
  EXPECT_EQ(goo({"output.checkpoint_every=4"}).output.checkpointEvery, 4);
  for (const char* bad : {"output.checkpoint_every=-1", "output.checkpoint_every=2.5", "output.checkpoint_every=auto"}) {
    auto scene = loadScene(std::string(MOLTEN_SOURCE_DIR) + "/scenes/goo_dam_break.json", {bad});
    ASSERT_FALSE(scene.ok()) << bad;
    EXPECT_NE(scene.error().message.find("output.checkpoint_every"), std::string::npos) << scene.error().message;
  }
}

TEST(CheckpointEvery, ResumeFromAnOlderCheckpointRewritesTheLaterFramesByteForByte) {
  TempDir tmp;
  const Scene scene = goo();
  const fs::path straight = tmp.path / "straight", killed = tmp.path / "killed";
  auto s = run(scene, {straight, 8, 3});
  ASSERT_TRUE(s.ok()) << s.error().message;
  EXPECT_EQ(s->checkpointFrame, 8);  // the last frame always gets one
  // A kill after frame 5 with every 3: frames 1..5 on disk and listed, the checkpoint at 3.
  ASSERT_TRUE(run(scene, {killed, 3, 3}).ok());
  const std::string at3 = bytes(killed / "checkpoint.bin");
  ASSERT_TRUE(run(scene, {killed, 5, 3, true}).ok());
  std::ofstream(killed / "checkpoint.bin", std::ios::binary) << at3;
  ASSERT_EQ(checkpointFrame(killed), 3);
  ASSERT_EQ(listedFrames(killed), (std::vector<int>{1, 2, 3, 4, 5}));
  auto resumed = run(scene, {killed, 8, 3, true});
  ASSERT_TRUE(resumed.ok()) << resumed.error().message;
  EXPECT_EQ(resumed->status, "complete");
  EXPECT_EQ(listedFrames(killed), (std::vector<int>{1, 2, 3, 4, 5, 6, 7, 8}));
  for (int f = 1; f <= 8; ++f)
    EXPECT_EQ(bytes(killed / frameFileName(f)), bytes(straight / frameFileName(f))) << "frame " << f;
  EXPECT_EQ(readJsonFile((killed / "manifest.json").string())["state_hash"],
            readJsonFile((straight / "manifest.json").string())["state_hash"]);
  EXPECT_EQ(checkpointFrame(killed), 8);
}

TEST(CheckpointEvery, AnInterruptCheckpointsTheLastFrameAndResumesBitExact) {
  TempDir tmp;
  const Scene scene = goo();
  const fs::path straight = tmp.path / "straight", stopped = tmp.path / "stopped";
  ASSERT_TRUE(run(scene, {straight, 7, 3}).ok());
  auto s = run(scene, {stopped, 7, 3, false, 4});  // 4 is not a multiple of 3
  ASSERT_TRUE(s.ok()) << s.error().message;
  EXPECT_EQ(s->status, "interrupted");
  EXPECT_EQ(s->framesWritten, 4);
  EXPECT_EQ(checkpointFrame(stopped), 4);
  EXPECT_EQ(readJsonFile((stopped / "manifest.json").string())["checkpoint_frame"], 4);
  auto info = describeCache(stopped.string());
  ASSERT_TRUE(info.ok());
  EXPECT_NE(info->find("checkpoint: frame 4 (every 3;"), std::string::npos) << info.value();
  ASSERT_TRUE(run(scene, {stopped, 7, 3, true}).ok());
  for (int f = 1; f <= 7; ++f)
    EXPECT_EQ(bytes(stopped / frameFileName(f)), bytes(straight / frameFileName(f))) << "frame " << f;
}

// An SPH run whose domain removes particles in the last step of a frame: its warm starts are laid
// out for the particles before the removal, and carry their ids, so its checkpoint loads and the
// resumed frames are the straight run's bytes (the checkpoint was refused before: "model state
// does not match the particles").
TEST(CheckpointEvery, AnSphRunThatRemovesParticlesResumesBitExact) {
  TempDir tmp;
  auto scene = loadScene(std::string(MOLTEN_SOURCE_DIR) + "/scenes/lava_release_2d.json",
                         {"domain.min=[-1,-1]", "domain.max=[0.26,1]", "time.substeps=3"});
  ASSERT_TRUE(scene.ok()) << scene.error().message;
  const fs::path straight = tmp.path / "straight", resumed = tmp.path / "resumed";
  ASSERT_TRUE(run(scene.value(), {straight, 12, 1}).ok());
  const nlohmann::json manifest = readJsonFile((straight / "manifest.json").string());
  ASSERT_GT(manifest["frames"][7]["removed"].get<int>(), 0);  // frame 8 removes particles
  ASSERT_TRUE(run(scene.value(), {resumed, 8, 1}).ok());
  auto s = run(scene.value(), {resumed, 12, 1, true});
  ASSERT_TRUE(s.ok()) << s.error().message;
  for (int f = 9; f <= 12; ++f)
    EXPECT_EQ(bytes(resumed / frameFileName(f)), bytes(straight / frameFileName(f))) << "frame " << f;
}

TEST(CheckpointEvery, AFailedFrameWriteStopsTheRunKeepingEveryFrameWritten) {
  TempDir tmp;
  const Scene scene = goo();
  const fs::path dir = tmp.path / "blocked", straight = tmp.path / "straight";
  fs::create_directories(dir / frameFileName(4) / "in_the_way");  // the rename onto frame 4 fails
  auto s = run(scene, {dir, 7, 2});
  ASSERT_FALSE(s.ok());
  const std::string& m = s.error().message;
  EXPECT_NE(m.find(frameFileName(4)), std::string::npos) << m;
  EXPECT_NE(m.find("frames 1..3"), std::string::npos) << m;
  EXPECT_NE(m.find("continue from frame 2"), std::string::npos) << m;
  EXPECT_NE(m.find("--resume"), std::string::npos) << m;
  EXPECT_EQ(listedFrames(dir), (std::vector<int>{1, 2, 3}));
  EXPECT_EQ(checkpointFrame(dir), 2);
  EXPECT_FALSE(fs::exists(dir / frameFileName(5)));
  for (const auto& e : fs::directory_iterator(dir))
    EXPECT_EQ(e.path().string().find(".tmp"), std::string::npos) << e.path();
  fs::remove_all(dir / frameFileName(4));
  ASSERT_TRUE(run(scene, {dir, 7, 2, true}).ok());
  ASSERT_TRUE(run(scene, {straight, 7, 2}).ok());
  for (int f = 1; f <= 7; ++f) EXPECT_EQ(bytes(dir / frameFileName(f)), bytes(straight / frameFileName(f))) << f;
}

}  // namespace
}  // namespace molten
