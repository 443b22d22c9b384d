// The preview renderer against known answers: a ball projects to the predicted disc, colour-map
// ends land where the attribute extremes are, films decode to the frames put in, and bad settings
// name their key.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <numbers>
#include <random>

#include <nlohmann/json.hpp>

#include "core/parallel.h"
#include "io/atomic_file.h"
#include "io/ply.h"
#include "pipeline/preview_hook.h"
#include "pipeline/render_cache.h"
#include "pipeline/run.h"
#include "render/film.h"
#include "render/preview.h"

namespace molten {
namespace {
namespace fs = std::filesystem;

struct Particle {
  Vec3 x;
  float age = 0.0f;
  float temperature = 300.0f;
};

ParticleFrame makeFrame(const std::vector<Particle>& ps) {
  ParticleFrame f;
  f.count = ps.size();
  const char* names[] = {"x", "y", "z", "vx", "vy", "vz", "age", "temperature"};
  for (const char* n : names) f.columns.push_back({n, false, std::vector<float>(ps.size(), 0.0f), {}});
  for (std::size_t i = 0; i < ps.size(); ++i) {
    for (int k = 0; k < 3; ++k) f.columns[std::size_t(k)].values[i] = float(ps[i].x[k]);
    f.columns[6].values[i] = ps[i].age;
    f.columns[7].values[i] = ps[i].temperature;
  }
  f.columns.push_back({"id", true, {}, std::vector<std::uint32_t>(ps.size(), 0)});
  return f;
}

/// Uniform random points in a ball (rejection sampling), seeded.
std::vector<Particle> ball(const Vec3& center, double radius, std::size_t n, unsigned seed, float age = 0.0f) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-radius, radius);
  std::vector<Particle> ps;
  while (ps.size() < n) {
    const Vec3 p{{u(rng), u(rng), u(rng)}};
    if (squaredNorm(p) <= radius * radius) ps.push_back({center + p, age});
  }
  return ps;
}

/// Looks along +y at the origin from 4 m, z up: world x is image right, world z image up.
PreviewSettings frontView(int width, int height) {
  PreviewSettings s;
  s.width = width;
  s.height = height;
  s.ground = false;
  s.radius = 0.02;
  s.camera = CameraSettings{Vec3{{0.0, -4.0, 0.0}}, Vec3{}, Vec3{{0.0, 0.0, 1.0}}, 30.0};
  return s;
}

Image render(const std::vector<Particle>& ps, const PreviewSettings& s, int dimension = 3) {
  PreviewContext context;
  context.dimension = dimension;
  context.particleSpacing = 0.04;
  auto image = renderPreview(makeFrame(ps), s, context);
  EXPECT_TRUE(image.ok()) << (image.ok() ? "" : image.error().message);
  return image.ok() ? image.value() : Image{};
}

bool differs(const Image& a, const Image& b, int x, int y) {
  const auto p = a.pixel(x, y), q = b.pixel(x, y);
  return std::abs(p[0] - q[0]) + std::abs(p[1] - q[1]) + std::abs(p[2] - q[2]) > 6;
}

TEST(Render, BallCoversItsProjectedDisc) {
  const int w = 320, h = 240;
  const PreviewSettings s = frontView(w, h);
  const double R = 0.5, r = s.radius;
  const Vec3 center{{0.5, 0.0, 0.25}};  // off-axis: checks image right = +x and image up = +z
  const Image img = render(ball(center, R - r, 20000, 7), s);
  const Image empty = render({}, s);
  // A sphere of radius R at distance D subtends asin(R / D); its centre projects by x / y.
  const double focal = 0.5 * h / std::tan(15.0 * std::numbers::pi / 180.0);
  const double D = norm(center - Vec3{{0.0, -4.0, 0.0}});
  const double rho = focal * std::tan(std::asin(R / D));
  const double cx = 0.5 * w + focal * center[0] / 4.0, cy = 0.5 * h - focal * center[2] / 4.0;
  int in = 0, inCovered = 0, out = 0, outCovered = 0;
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const double d = std::hypot(x + 0.5 - cx, y + 0.5 - cy);
      const bool covered = differs(img, empty, x, y);
      if (d < rho) ++in, inCovered += covered;
      else ++out, outCovered += covered;
    }
  EXPECT_GT(rho, 30.0);
  EXPECT_GT(double(inCovered) / in, 0.95) << "inside the disc of radius " << rho << " px";
  EXPECT_LT(double(outCovered) / out, 0.02);
  EXPECT_LT(outCovered, int(0.1 * in)) << "nothing but the ball is drawn";
}

std::array<double, 3> meanLinear(const Image& img, const Image& empty, int x0, int x1) {
  std::array<double, 3> sum{};
  int n = 0;
  for (int y = 0; y < img.height; ++y)
    for (int x = x0; x < x1; ++x) {
      if (!differs(img, empty, x, y)) continue;
      const auto p = img.pixel(x, y);
      for (int k = 0; k < 3; ++k) sum[std::size_t(k)] += linearFromSrgb(p[std::size_t(k)] / 255.0);
      ++n;
    }
  EXPECT_GT(n, 500);
  for (double& v : sum) v /= std::max(n, 1);
  return sum;
}

/// Lambert shading scales all three channels alike, so chromaticity survives the lighting.
std::array<double, 3> chromaticity(double r, double g, double b) {
  const double sum = r + g + b;
  return {r / sum, g / sum, b / sum};
}

void expectHue(const std::array<double, 3>& got, const Rgb& want, const char* what) {
  const auto a = chromaticity(got[0], got[1], got[2]), b = chromaticity(want.r, want.g, want.b);
  for (int k = 0; k < 3; ++k) EXPECT_NEAR(a[std::size_t(k)], b[std::size_t(k)], 0.03) << what << " channel " << k;
}

double luminance(const std::array<double, 3>& c) { return 0.2126 * c[0] + 0.7152 * c[1] + 0.0722 * c[2]; }

TEST(Render, AgeMapEndsSitOnTheYoungestAndOldest) {
  const int w = 320, h = 160;
  const PreviewSettings s = frontView(w, h);
  auto ps = ball(Vec3{{-0.6, 0.0, 0.0}}, 0.3, 6000, 1, 0.0f);  // youngest, image left
  const auto old = ball(Vec3{{0.6, 0.0, 0.0}}, 0.3, 6000, 2, 12.0f);
  ps.insert(ps.end(), old.begin(), old.end());
  const Image img = render(ps, s), empty = render({}, s);
  const auto young = meanLinear(img, empty, 0, w / 2), aged = meanLinear(img, empty, w / 2, w);
  expectHue(young, ageRamp(0.0), "young");
  expectHue(aged, ageRamp(1.0), "old");
  EXPECT_GT(luminance(young), 8.0 * luminance(aged)) << "darker = older";
}

TEST(Render, TemperatureGlowsWithKelvin) {
  const int w = 320, h = 160;
  PreviewSettings s = frontView(w, h);
  s.attribute = ColorAttribute::Temperature;
  auto ps = ball(Vec3{{-0.6, 0.0, 0.0}}, 0.3, 6000, 3);
  for (auto& p : ps) p.temperature = 1500.0f;
  auto cold = ball(Vec3{{0.6, 0.0, 0.0}}, 0.3, 6000, 4);
  for (auto& p : cold) p.temperature = 1000.0f;
  ps.insert(ps.end(), cold.begin(), cold.end());
  const Image img = render(ps, s), empty = render({}, s);
  const auto hot = meanLinear(img, empty, 0, w / 2), warm = meanLinear(img, empty, w / 2, w);
  // No film range and no solidus: the frame's own range, 1000..1500 K, sets the exposure.
  const ColorMap map(ColorAttribute::Temperature, {1000.0, 1500.0});
  expectHue(hot, map(1500.0), "1500 K");
  expectHue(warm, map(1000.0), "1000 K");
  EXPECT_GT(luminance(hot), 3.0 * luminance(warm));
  EXPECT_GT(warm[0], 2.0 * warm[1]) << "1000 K is red";
  EXPECT_GT(warm[1], warm[2]);
  const Rgb crust = map(700.0);
  EXPECT_LT(luminance({crust.r, crust.g, crust.b}), 0.02) << "below the Draper point: crust";
}

TEST(Render, TwoDimensionalViewShowsThePlaneWithYUp) {
  PreviewSettings s;
  s.width = 200;
  s.height = 200;
  std::vector<Particle> ps;
  for (int i = 0; i < 400; ++i) ps.push_back({Vec3{{0.01 * (i % 20), 0.01 * (i / 20), 0.0}}, 0.0f});
  ps.push_back({Vec3{{1.0, 1.0, 0.0}}, 5.0f});  // a lone old particle at the top-right corner
  const Image img = render(ps, s, 2);
  // The young block fills the bottom-left; its colour is the map's young end, brighter than the
  // top-left corner's background.
  const auto p = img.pixel(15, 185), bg = img.pixel(15, 15);
  EXPECT_GT(p[0], bg[0] + 100);
  EXPECT_GT(p[0], p[2]);
}

TEST(Render, SameImageAtAnyThreadCount) {
  PreviewSettings s;
  s.width = 256;
  s.height = 144;
  const auto ps = ball(Vec3{{0.0, 0.0, 0.5}}, 0.5, 5000, 9);
  Image serial, parallel;
  {
    ThreadLimit one(1);
    serial = render(ps, s);
  }
  parallel = render(ps, s);
  EXPECT_EQ(serial.rgb, parallel.rgb);
}

fs::path scratchDirectory(const std::string& name) {
  const fs::path dir = fs::temp_directory_path() / ("molten_test_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

std::string capture(const std::string& command) {
  std::string out;
  FILE* pipe = ::popen(command.c_str(), "r");
  if (!pipe) return out;
  char buffer[4096];
  while (std::size_t n = std::fread(buffer, 1, sizeof buffer, pipe)) out.append(buffer, n);
  ::pclose(pipe);
  return out;
}

TEST(Render, FilmDecodesToTheFramesPutIn) {
  // scripts/setup.sh installs ffmpeg: a missing encoder is a failure here, never a skip.
  ASSERT_TRUE(programOnPath("ffmpeg") && programOnPath("ffprobe")) << "ffmpeg/ffprobe not installed";
  const fs::path dir = scratchDirectory("film");
  Scene scene;
  scene.file = "film_test.json";
  scene.output.previewJson = {{"width", 160}, {"height", 96}};
  auto session = makePreviewSession(scene, dir.string());
  ASSERT_TRUE(session.ok()) << session.error().message;
  for (int f = 1; f <= 12; ++f) {
    const Status s = session.value()->addFrame(f, makeFrame(ball(Vec3{{0.05 * f, 0.0, 0.4}}, 0.3, 800, unsigned(f))));
    ASSERT_TRUE(s.ok()) << s.error().message;
  }
  auto film = session.value()->finish(24.0);
  ASSERT_TRUE(film.ok()) << film.error().message;
  EXPECT_EQ(film.value(), (dir / "preview.mp4").string());
  EXPECT_TRUE(fs::exists(dir / "preview" / "frame_0012.png"));
  const nlohmann::json probe = nlohmann::json::parse(capture(
      "ffprobe -v error -select_streams v:0 -count_frames -show_entries stream=codec_name,width,height,nb_read_frames "
      "-of json " + film.value()));
  const nlohmann::json& stream = probe.at("streams").at(0);
  EXPECT_EQ(stream.at("codec_name"), "h264");
  EXPECT_EQ(stream.at("width"), 160);
  EXPECT_EQ(stream.at("height"), 96);
  EXPECT_EQ(stream.at("nb_read_frames"), "12");
  for (const auto& entry : fs::directory_iterator(dir))
    EXPECT_EQ(entry.path().string().find(".tmp"), std::string::npos) << "left behind: " << entry.path();
  fs::remove_all(dir);
}

TEST(Render, MissingEncoderSaysHowToInstallIt) {
  EXPECT_EQ(encoderMissing("ffmpeg").message, "ffmpeg not found: install it with apt-get install ffmpeg");
  const fs::path dir = scratchDirectory("noencoder");
  FilmSettings s{dir.string(), 1, 1, 24.0, 16, 16, (dir / "a.mp4").string(), (dir / "log").string(),
                 "molten-no-such-encoder"};
  auto film = encodeFilm(s);
  ASSERT_FALSE(film.ok());
  EXPECT_NE(film.error().message.find("molten-no-such-encoder not found"), std::string::npos) << film.error().message;
  fs::remove_all(dir);
}

std::string previewError(const nlohmann::json& preview) {
  auto s = parsePreviewSettings(preview, "scene.json");
  return s.ok() ? std::string("(accepted)") : s.error().message;
}

TEST(Render, BadPreviewSettingsNameTheKey) {
  using nlohmann::json;
  EXPECT_EQ(previewError(json{{"widht", 100}}), "scene.json: output.preview.widht: unknown key");
  EXPECT_NE(previewError(json{{"attribute", "colour"}}).find("scene.json: output.preview.attribute: unknown value"),
            std::string::npos);
  EXPECT_NE(previewError(json{{"width", 8}}).find("output.preview.width: must be >= 16"), std::string::npos);
  EXPECT_NE(previewError(json{{"width", 641}}).find("output.preview.width: must be even"), std::string::npos);
  EXPECT_EQ(previewError(json{{"width", 641}, {"film", false}}), "(accepted)");
  EXPECT_NE(previewError(json{{"range", {2.0, 1.0}}}).find("output.preview.range: expected [min, max]"),
            std::string::npos);
  EXPECT_NE(previewError(json{{"camera", {{"position", {0, 0, 1}}, {"look_at", {0, 0, 1}}}}})
                .find("output.preview.camera.position"), std::string::npos);
  EXPECT_NE(previewError(json{{"camera", {{"position", {0, 0, 1}}, {"look_at", {0, 0, 0}}, {"zoom", 2}}}})
                .find("output.preview.camera.zoom: unknown key"), std::string::npos);
  EXPECT_NE(previewError(json{{"radius", -1.0}}).find("output.preview.radius"), std::string::npos);
  EXPECT_EQ(previewError(json{}), "(accepted)");
  EXPECT_EQ(previewError(nullptr), "(accepted)");
}

TEST(Render, TwoDimensionalSceneRejectsACamera) {
  Scene scene;
  scene.file = "flat.json";
  scene.dimension = 2;
  scene.output.previewJson = {{"film", false}, {"camera", {{"position", {0, 0, 5}}, {"look_at", {0, 0, 0}},
                                                           {"up", {0, 1, 0}}}}};
  const fs::path dir = scratchDirectory("flat");
  auto session = makePreviewSession(scene, dir.string());
  ASSERT_FALSE(session.ok());
  EXPECT_NE(session.error().message.find("flat.json: output.preview.camera"), std::string::npos);
  fs::remove_all(dir);
}

TEST(Render, MissingAttributeIsAnErrorNamingTheColumns) {
  PreviewSettings s;
  s.attribute = ColorAttribute::Temperature;
  ParticleFrame f = makeFrame(ball(Vec3{}, 0.2, 10, 1));
  f.columns.erase(f.columns.begin() + 7);  // temperature
  auto image = renderPreview(f, s, PreviewContext{});
  ASSERT_FALSE(image.ok());
  EXPECT_NE(image.error().message.find("no \"temperature\" column"), std::string::npos) << image.error().message;
}

/// A cache as a run leaves it: manifest.json plus frame_NNNN.ply.
fs::path writeCache(int frames) {
  const fs::path dir = scratchDirectory("cache");
  for (int f = 1; f <= frames; ++f)
    EXPECT_TRUE(writePly((dir / frameFileName(f)).string(), makeFrame(ball(Vec3{{0.0, 0.0, 0.3}}, 0.3, 500, unsigned(f)))).ok());
  const nlohmann::json manifest = {{"dimension", 3}, {"fps", 24.0}, {"frames_written", frames},
                                   {"scene", {{"particle_spacing", 0.04}, {"output", {{"directory", "x"}}}}}};
  EXPECT_TRUE(writeFileAtomic((dir / "manifest.json").string(), manifest.dump()).ok());
  return dir;
}

TEST(Render, RenderCacheWritesTheAskedFrames) {
  const fs::path dir = writeCache(4);
  RenderOptions o;
  o.cache = dir.string();
  o.frames = "2:3";
  o.overrides.width = 96;
  o.overrides.height = 64;
  auto done = renderCache(o);
  ASSERT_TRUE(done.ok()) << done.error().message;
  EXPECT_EQ(done->directory, (dir / "preview").string());
  EXPECT_FALSE(fs::exists(dir / "preview" / "frame_0001.png"));
  EXPECT_TRUE(fs::exists(dir / "preview" / "frame_0002.png"));
  EXPECT_TRUE(fs::exists(dir / "preview" / "frame_0003.png"));
  EXPECT_FALSE(fs::exists(dir / "preview" / "frame_0004.png"));

  o.overrides.attribute = "colour";
  auto bad = renderCache(o);
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.error().message.find("unknown attribute \"colour\""), std::string::npos);
  o.cache = (dir / "nothing_here").string();
  bad = renderCache(o);
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.error().message.find("no such cache directory"), std::string::npos);
  fs::remove_all(dir);
}

TEST(Render, FrameSpansParseAndStayInTheCache) {
  EXPECT_EQ(parseFrameSpan("2:5", 10)->first, 2);
  EXPECT_EQ(parseFrameSpan("2:5", 10)->last, 5);
  EXPECT_EQ(parseFrameSpan("3:", 10)->last, 10);
  EXPECT_EQ(parseFrameSpan(":4", 10)->first, 1);
  EXPECT_EQ(parseFrameSpan("7", 10)->first, 7);
  EXPECT_EQ(parseFrameSpan("7", 10)->last, 7);
  EXPECT_FALSE(parseFrameSpan("0:3", 10).ok());
  EXPECT_FALSE(parseFrameSpan("5:2", 10).ok());
  EXPECT_FALSE(parseFrameSpan("1:11", 10).ok());
  EXPECT_FALSE(parseFrameSpan("a:b", 10).ok());
}

}  // namespace
}  // namespace molten
