// Material layer: presets against the published laws evaluated independently here, the crystal
// and yield laws, curves, and strict errors for bad material input.
#include <cmath>
#include <string>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "material/curves.h"
#include "material/rheology.h"
#include "scene/scene.h"
#include "scene/thermal_keys.h"

namespace molten {
namespace {

MaterialSettings preset(const std::string& name) {
  const nlohmann::json j = {{"preset", name}};
  return readMaterial(ObjectReader(j, "test.json", "thermal.material"));
}

// VFT constants copied by hand from shared/docs/lava_physics.md §2 (GRD 2008 / PyFLOWGO table).
struct VftCase { const char* preset; double A, B, C; };
constexpr VftCase kVft[] = {
    {"basalt_mauna_loa_1984", -4.52, 5558.0, 582.9},
    {"basalt_mauna_ulu_1974", -4.7, 5429.7, 595.5},
    {"andesite", -4.55, 7794.0, 502.0},
    {"rhyolite", -4.55, 11770.0, 270.0},
};

TEST(MaterialPresets, VftMeltViscosityMatchesThePublishedConstants) {
  for (const VftCase& c : kVft) {
    const MaterialSettings m = preset(c.preset);
    ASSERT_EQ(m.viscosityLaw, ViscosityLaw::Vft) << c.preset;
    for (double T : {1173.15, 1423.15}) {
      const double expected = std::pow(10.0, c.A + c.B / (T - c.C));
      EXPECT_NEAR(meltViscosity(m, T) / expected, 1.0, 1e-12) << c.preset << " at " << T << " K";
    }
  }
  // lava_physics.md §2: basalt ~1e2-1e3 Pa s near 1100-1150 C, rhyolite >= 1e8 Pa s below 900 C.
  const double basalt = meltViscosity(preset("basalt_mauna_loa_1984"), 1398.15);
  EXPECT_GT(basalt, 1e2);
  EXPECT_LT(basalt, 1e3);
  EXPECT_GE(meltViscosity(preset("rhyolite"), 1173.15), 1e8);
}

// Arrhenius analogues: mu_ref exp(b (T_ref - T)) with the values stated in their preset files.
struct ArrheniusCase { const char* preset; double muRef, Tref, b; };
constexpr ArrheniusCase kArrhenius[] = {
    {"honey", 10.0, 293.15, 0.14},
    {"golden_syrup", 50.0, 293.15, 0.11},
    {"silicone_oil", 9.7, 298.15, 0.017},
};

TEST(MaterialPresets, AnalogueViscosityMatchesArrhenius) {
  for (const ArrheniusCase& c : kArrhenius) {
    const MaterialSettings m = preset(c.preset);
    ASSERT_EQ(m.viscosityLaw, ViscosityLaw::Arrhenius) << c.preset;
    for (double T : {283.15, 313.15}) {
      const double expected = c.muRef * std::exp(c.b * (c.Tref - T));
      EXPECT_NEAR(viscosity(m, T) / expected, 1.0, 1e-12) << c.preset << " at " << T << " K";
    }
  }
}

TEST(MaterialPresets, EveryShippedPresetLoadsAndValidates) {
  const auto names = materialPresetNames();
  EXPECT_EQ(names.size(), 7u);
  for (const std::string& n : names) EXPECT_TRUE(validateMaterial(preset(n)).ok()) << n;
}

TEST(Rheology, EinsteinRoscoeAndYieldLaws) {
  const MaterialSettings m = preset("basalt_mauna_ulu_1974");  // crystals 0 at 1423.15 K -> 0.45 at 1253.15 K
  const double T = 1338.15, phi = 0.5 * 0.45;
  EXPECT_NEAR(crystalFraction(m, T), phi, 1e-12);
  const double expected = std::pow(10.0, -4.7 + 5429.7 / (T - 595.5)) * std::pow(1.0 - 1.51 * phi, -2.5);
  EXPECT_NEAR(viscosity(m, T) / expected, 1.0, 1e-12);
  EXPECT_NEAR(yieldStress(m, T), 6500.0 * std::pow(phi, 2.85), 1e-9);  // Ryerson 1988
  MaterialSettings d = m;
  d.yieldLaw = YieldLaw::Dragoni;
  EXPECT_NEAR(yieldStress(d, m.eruptionTemperature - 50.0), 0.01 * (std::exp(0.08 * 50.0) - 1.0), 1e-12);
  EXPECT_EQ(viscosity(m, 500.0), m.maxViscosity);  // below C: capped, not NaN
}

TEST(Curves, PiecewiseLinearAndStrict) {
  Curve c{CurveInput::Temperature, {{1000.0, 30.0}, {1200.0, 10.0}, {1400.0, 2.0}}};
  EXPECT_DOUBLE_EQ(c(900.0), 30.0);
  EXPECT_DOUBLE_EQ(c(1100.0), 20.0);
  EXPECT_DOUBLE_EQ(c(1300.0), 6.0);
  EXPECT_DOUBLE_EQ(c(1500.0), 2.0);
  EXPECT_TRUE(validateCurve(c, 0.0).ok());
  c.keys[2].first = 1200.0;
  EXPECT_FALSE(validateCurve(c, 0.0).ok());
  EXPECT_FALSE(validateCurve(Curve{}, 0.0).ok());
}

// A NaN temperature (a diverging run, before its finite check stops it) brackets no key: the
// search ran to end() and read one pair past the keys (ASan: heap-buffer-overflow in Curve()).
// The sanitizer build (scripts/sanitize.sh) fails this test without the isnan guard.
TEST(Curves, NaNInputGivesNaNAndReadsNoKeyPastTheEnd) {
  const double nan = std::nan("");
  for (std::size_t n = 1; n <= 3; ++n) {
    Curve c{CurveInput::Temperature, {}};
    for (std::size_t k = 0; k < n; ++k) c.keys.push_back({1000.0 + 100.0 * double(k), 5.0 - double(k)});
    EXPECT_TRUE(std::isnan(c(nan))) << n << " keys";
    EXPECT_DOUBLE_EQ(c(HUGE_VAL), c.keys.back().second);
    EXPECT_DOUBLE_EQ(c(-HUGE_VAL), c.keys.front().second);
  }
}

nlohmann::json thermalScene(const nlohmann::json& material) {
  return {{"dimension", 2},
          {"time", {{"frames", 2}}},
          {"particle_spacing", 0.02},
          {"model", {{"type", "clavet"}, {"radius", 0.05}}},
          {"thermal", {{"material", material}}},
          {"emitters", {{{"type", "box"}, {"min", {0, 0}}, {"max", {0.1, 0.1}}}}},
          {"output", {{"directory", "out/x"}}}};
}

std::string errorOf(const nlohmann::json& scene) {
  const Result<Scene> r = parseScene(scene, "bad.json");
  return r.ok() ? std::string("(no error)") : r.error().message;
}

TEST(MaterialErrors, AreOneLineAndNameFileAndKey) {
  EXPECT_EQ(errorOf(thermalScene({{"preset", "basalt_mauna_ulu_1974"}})), "(no error)");
  const std::string unknown = errorOf(thermalScene({{"preset", "basalt_atlantis"}}));
  EXPECT_NE(unknown.find("bad.json: thermal.material.preset: unknown preset 'basalt_atlantis' (known: andesite,"),
            std::string::npos) << unknown;
  EXPECT_EQ(errorOf(thermalScene({{"preset", "andesite"}, {"conductivity", -1.0}})),
            "bad.json: thermal.material.conductivity: must be >= 0.0 (got -1.0)");
  const std::string solidus = errorOf(thermalScene({{"preset", "andesite"}, {"solidus_temperature", 1400.0}}));
  EXPECT_EQ(solidus.rfind("bad.json: thermal.material.solidus_temperature: must be below eruption_temperature", 0), 0u)
      << solidus;
  EXPECT_EQ(errorOf(thermalScene({{"preset", "andesite"}, {"conductivty", 1.0}})),
            "bad.json: thermal.material.conductivty: unknown key");
  EXPECT_EQ(errorOf(thermalScene({{"preset", "andesite"}, {"viscosity_law", "power"}})).rfind(
                "bad.json: thermal.material.viscosity_law:", 0), 0u);
  for (const std::string& e : {unknown, solidus}) EXPECT_EQ(e.find('\n'), std::string::npos);
}

TEST(MaterialErrors, SceneDensityFollowsTheMaterial) {
  const Result<Scene> r = parseScene(thermalScene({{"preset", "andesite"}}), "ok.json");
  ASSERT_TRUE(r.ok()) << r.error().message;
  EXPECT_EQ(r->density, 2500.0);  // particle masses use the material's density
  nlohmann::json s = thermalScene({{"preset", "andesite"}});
  s["density"] = 1000.0;
  EXPECT_EQ(errorOf(s), "bad.json: density: 1000 differs from thermal.material.density (2500); omit one");
}

TEST(MaterialErrors, CurvesAndTemperaturesNeedTheirContext) {
  nlohmann::json s = thermalScene({{"preset", "andesite"}});
  s["thermal"]["coefficients"] = {{"linear_viscosity", {{"of", "temperature"},
                                                        {"keys", {{{"temperature", 1300}, {"value", 5}},
                                                                  {{"temperature", 1200}, {"value", 9}}}}}}};
  EXPECT_EQ(errorOf(s).rfind("bad.json: thermal.coefficients.linear_viscosity.keys: key 1: inputs must be strictly increasing", 0), 0u)
      << errorOf(s);
  // A heat sink means nothing without heat transfer; an emitter temperature without a thermal
  // section only labels the particles (for rendering), so that one is accepted.
  nlohmann::json cold = thermalScene({{"preset", "andesite"}});
  cold.erase("thermal");
  cold["emitters"][0]["temperature"] = 1300.0;
  EXPECT_EQ(errorOf(cold), "(no error)");
  cold["colliders"] = {{{"type", "plane"}, {"point", {0, 0, 0}}, {"normal", {0, 0, 1}}, {"temperature", 300.0}}};
  EXPECT_EQ(errorOf(cold), "bad.json: colliders[0].temperature: needs a \"thermal\" section in the scene");
}

}  // namespace
}  // namespace molten
