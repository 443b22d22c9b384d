#include "scene/thermal_keys.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>

#include <fmt/format.h>

#ifndef MOLTEN_MATERIALS_DIR
#define MOLTEN_MATERIALS_DIR "materials"
#endif

namespace molten {

const std::vector<FieldSpec<MaterialSettings>>& materialKeys() {
  using S = MaterialSettings;
  static const std::vector<FieldSpec<S>> table = {
      {"density", &S::density, "kg/m^3", kPositive, "dense-rock (or fluid) density"},
      {"heat_capacity", &S::heatCapacity, "J/kg/K", kPositive, "specific heat c"},
      {"conductivity", &S::conductivity, "W/m/K", kNonNegative, "thermal conductivity k"},
      {"emissivity", &S::emissivity, "1", kUnit, "epsilon of the radiating surface"},
      {"eruption_temperature", &S::eruptionTemperature, "K", kPositive, "default emission temperature"},
      {"solidus_temperature", &S::solidusTemperature, "K", kPositive, "particles freeze below it; < eruption"},
      {"latent_heat", &S::latentHeat, "J/kg", kNonNegative, "released at the solidus (enthalpy method)"},
      {"viscosity_law",
       ChoiceField<S>{{"vft", "arrhenius"}, [](S& s, int v) { s.viscosityLaw = ViscosityLaw(v); },
                      [](const S& s) { return int(s.viscosityLaw); }},
       "", kAny, "vft: log10 mu = A + B/(T - C) (GRD 2008); arrhenius: mu_ref exp(b (T_ref - T))"},
      {"vft_a", &S::vftA, "log10(Pa s)", kAny, "VFT A"},
      {"vft_b", &S::vftB, "K", kPositive, "VFT B"},
      {"vft_c", &S::vftC, "K", kNonNegative, "VFT C; < solidus"},
      {"reference_viscosity", &S::referenceViscosity, "Pa s", kPositive, "Arrhenius mu_ref"},
      {"reference_temperature", &S::referenceTemperature, "K", kPositive, "Arrhenius T_ref"},
      {"arrhenius_slope", &S::arrheniusSlope, "1/K", kNonNegative, "Arrhenius b (Dragoni 1989: 0.04)"},
      {"crystal_law",
       ChoiceField<S>{{"none", "einstein_roscoe"}, [](S& s, int v) { s.crystalLaw = CrystalLaw(v); },
                      [](const S& s) { return int(s.crystalLaw); }},
       "", kAny, "einstein_roscoe: mu_r = (1 - 1.51 phi)^-2.5"},
      {"liquidus_temperature", &S::liquidusTemperature, "K", kPositive, "phi = 0 above; > solidus"},
      {"max_crystals", &S::maxCrystals, "1", Range{0.0, 1.0 / 1.51, false, true}, "phi at the solidus"},
      {"yield_law",
       ChoiceField<S>{{"none", "ryerson", "dragoni"}, [](S& s, int v) { s.yieldLaw = YieldLaw(v); },
                      [](const S& s) { return int(s.yieldLaw); }},
       "", kAny, "ryerson: 6500 phi^2.85 Pa; dragoni: 0.01 (exp(0.08 (T_erupt - T)) - 1) Pa"},
      {"max_viscosity", &S::maxViscosity, "Pa s", kPositive, "cap of mu (the laws diverge)"},
  };
  return table;
}

const std::vector<FieldSpec<ThermalSettings>>& thermalKeys() {
  using S = ThermalSettings;
  static const std::vector<FieldSpec<S>> table = {
      {"conduction", &S::conduction, "", kAny, "Cleary-Monaghan conduction between particles"},
      {"time_scale", &S::timeScale, "1", kPositive, "thermal dt = time_scale * dt (accelerated cooling)"},
      {"remelt", &S::remelt, "", kAny, "solid particles melt again above the solidus"},
      {"solidify_age", &S::solidifyAge, "s", kPositive, "freeze at this age (the seed's age-driven mode)"},
      {"contact_conductance", &S::contactConductance, "W/m^2/K", kNonNegative,
       "to colliders with a temperature", "2 conductivity / particle_spacing"},
  };
  return table;
}

const std::vector<FieldSpec<SurfaceLoss>>& surfaceLossKeys() {
  using S = SurfaceLoss;
  static const std::vector<FieldSpec<S>> table = {
      {"ambient_temperature", &S::ambientTemperature, "K", kPositive, "T_a of radiation and convection"},
      {"radiation", &S::radiation, "", kAny, "eps sigma (T^4 - T_a^4) from exposed particles"},
      {"convection", &S::convection, "W/m^2/K", kNonNegative, "h_c (FLOWGO: 8.7 at 5 m/s wind)"},
  };
  return table;
}

std::string materialsDirectory() {
  const char* env = std::getenv("MOLTEN_MATERIALS_DIR");
  return env && *env ? std::string(env) : std::string(MOLTEN_MATERIALS_DIR);
}

std::vector<std::string> materialPresetNames() {
  std::vector<std::string> names;
  std::error_code ec;
  for (const auto& entry : std::filesystem::directory_iterator(materialsDirectory(), ec))
    if (entry.path().extension() == ".json") names.push_back(entry.path().stem().string());
  std::sort(names.begin(), names.end());
  return names;
}

namespace {

void readMaterialFields(const ObjectReader& r, MaterialSettings& m) {
  m.name = r.string("name", m.name);
  readFields<MaterialSettings>(r, m, materialKeys());
}

MaterialSettings readPreset(const ObjectReader& scene, const std::string& name) {
  const auto known = materialPresetNames();
  if (std::find(known.begin(), known.end(), name) == known.end())
    scene.fail("preset", fmt::format("unknown preset '{}' (known: {}) in {}", name, fmt::join(known, ", "),
                                     materialsDirectory()));
  const std::string file = materialsDirectory() + "/" + name + ".json";
  const nlohmann::json root = readJsonFile(file);
  const ObjectReader r(root, file, "");
  MaterialSettings m;
  readMaterialFields(r, m);
  r.finish();
  if (Status s = validateMaterial(m); !s) throw SettingsError(fmt::format("{}: {}", file, s.error().message));
  return m;
}

Curve readCurve(const ObjectReader& r, double maxValue) {
  Curve c;
  c.input = r.choice("of", {"temperature", "age"}) == "age" ? CurveInput::Age : CurveInput::Temperature;
  const char* at = c.input == CurveInput::Age ? "age" : "temperature";
  for (const ObjectReader& k : r.objects("keys")) {
    c.keys.emplace_back(k.number(at), k.number("value"));
    k.finish();
  }
  if (Status s = validateCurve(c, 0.0, maxValue); !s) r.fail("keys", s.error().message);
  r.finish();
  return c;
}

void readCoefficients(const ObjectReader& r, ThermalSettings& t) {
  static const std::vector<std::pair<std::string, std::string>> names = {
      {"linear_viscosity", "clavet_linear_viscosity"}, {"quadratic_viscosity", "clavet_quadratic_viscosity"},
      {"spring_stiffness", "clavet_spring_stiffness"}, {"yield_ratio", "clavet_yield_ratio"},
      {"plasticity", "clavet_plasticity"}};
  for (const auto& [key, attribute] : names) {
    if (!r.has(key)) continue;
    const double maxValue = key == "yield_ratio" ? 1.0 : HUGE_VAL;  // gamma is a fraction of L
    t.coefficients.push_back({attribute, readCurve(r.object(key), maxValue)});
  }
  r.finish();
}

}  // namespace

MaterialSettings readMaterial(const ObjectReader& r) {
  MaterialSettings m = r.has("preset") ? readPreset(r, r.string("preset")) : MaterialSettings{};
  readMaterialFields(r, m);
  r.finish();
  if (Status s = validateMaterial(m); !s) {
    const std::string& msg = s.error().message;
    const auto colon = msg.find(':');
    r.fail(msg.substr(0, colon), msg.substr(colon + 2));
  }
  return m;
}

ThermalSettings readThermal(const ObjectReader& r, const std::string& model) {
  ThermalSettings t;
  t.material = readMaterial(r.object("material"));
  readFields<ThermalSettings>(r, t, thermalKeys());
  readFields<SurfaceLoss>(r, t.surface, surfaceLossKeys());
  if (r.has("coefficients")) {
    if (model != "clavet") r.fail("coefficients", "coefficient curves are supported for model type clavet only");
    readCoefficients(r.object("coefficients"), t);
  }
  r.finish();
  return t;
}

std::string thermalKeyReference() {
  return "## thermal\n\n" + describeFields<ThermalSettings>(thermalKeys()) + "\n" +
         describeFields<SurfaceLoss>(surfaceLossKeys()) + "\n## thermal.material\n\n" +
         describeFields<MaterialSettings>(materialKeys());
}

}  // namespace molten
