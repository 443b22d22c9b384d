// The seed_field model in scene files: parsing through seedFieldKeys(), scene-derived defaults,
// strict errors, and the host integrator (SeedFieldHost) on a small case with a known answer.
#include <gtest/gtest.h>

#include <string>

#include "models/seed_field_host.h"
#include "scene/scene.h"
#include "scene/seed_field_keys.h"

namespace molten {
namespace {

const std::string kLava = std::string(MOLTEN_SOURCE_DIR) + "/scenes/seed_lava.json";

TEST(SeedFieldScene, LavaSceneParses) {
  const Result<Scene> scene = loadScene(kLava);
  ASSERT_TRUE(scene.ok()) << scene.error().message;
  EXPECT_EQ(modelName(scene->model), "seed_field");
  EXPECT_EQ(std::get<SeedFieldSettings>(scene->model).mode, SeedFieldMode::Corrected);
  EXPECT_EQ(std::get<SeedFieldSettings>(scene->model).maxFrames, scene->time.frames);  // MAXFRAMES: the scene's frame count
  EXPECT_EQ(std::get<SeedFieldSettings>(scene->model).fps, scene->time.fps);
  EXPECT_EQ(std::get<SeedFieldSettings>(scene->model).collisionMargin, 0.5 * scene->particleSpacing);
}

TEST(SeedFieldScene, KeysOverrideAndModeChoice) {
  const Result<Scene> scene = loadScene(kLava, {"model.mode=literal", "model.max_frames=300", "model.visc=1"});
  ASSERT_FALSE(scene.ok());  // "visc" is not a key (the seed's name maps to "viscosity")
  EXPECT_NE(scene.error().message.find("model.visc"), std::string::npos) << scene.error().message;
  const Result<Scene> ok = loadScene(kLava, {"model.mode=literal", "model.max_frames=300", "model.viscosity=1"});
  ASSERT_TRUE(ok.ok()) << ok.error().message;
  EXPECT_EQ(std::get<SeedFieldSettings>(ok->model).mode, SeedFieldMode::Literal);
  EXPECT_EQ(std::get<SeedFieldSettings>(ok->model).maxFrames, 300);
  EXPECT_EQ(std::get<SeedFieldSettings>(ok->model).viscosity, 1.0);
}

TEST(SeedFieldScene, RejectsOutOfRange) {
  for (const char* bad : {"model.radius=0", "model.mode=\"sane\"", "model.impulse_scale=0", "model.cooling=-1",
                          "model.radius=0.01"}) {
    const Result<Scene> scene = loadScene(kLava, {bad});
    EXPECT_FALSE(scene.ok()) << bad;
    if (!scene.ok()) {
      EXPECT_NE(scene.error().message.find("model."), std::string::npos) << scene.error().message;
    }
  }
}

TEST(SeedFieldScene, KeyReferenceListsSeedKeys) {
  const std::string ref = sceneKeyReference();
  EXPECT_NE(ref.find("type \"seed_field\""), std::string::npos);
  for (const auto& key : seedFieldKeys()) {
    const std::string quoted = std::string("`") + key.key + "`";
    EXPECT_NE(ref.find(quoted), std::string::npos) << quoted;
  }
}

TEST(SeedFieldHostTest, LoneParticleFallsAtScaledGravity) {
  // One particle, no neighbours, no cooling: the field is m·0.1·g, so semi-implicit Euler gives
  // v_n = 0.1 g n dt and z_n = 0.1 g dt^2 n(n+1)/2 exactly (up to rounding).
  SeedFieldSettings s;
  s.cooling = 0.0;
  SeedFieldHost<3> host(s);
  ParticleSet<3> p;
  p.add(Vec3{}, Vec3{}, 2.0);
  const Vec3 g{{0.0, 0.0, -9.81}};
  const double dt = 0.01;
  const int steps = 50;
  for (int k = 0; k < steps; ++k) ASSERT_TRUE(host.step(p, {}, g, dt).finite);
  EXPECT_NEAR(p.velocities()[0][2], -0.981 * steps * dt, 1e-12);
  EXPECT_NEAR(p.positions()[0][2], -0.981 * dt * dt * steps * (steps + 1) / 2.0, 1e-12);
  EXPECT_NEAR(host.time(), steps * dt, 1e-12);
}

}  // namespace
}  // namespace molten
