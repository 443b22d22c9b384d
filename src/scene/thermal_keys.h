#pragma once
// The scene's "thermal" section and the material presets (materials/*.json): key tables that
// drive the parser, validation and the generated reference (docs/thermal.md).
#include <string>
#include <vector>

#include "io/strict_json.h"
#include "material/material.h"
#include "material/thermal_stage.h"

namespace molten {

const std::vector<FieldSpec<MaterialSettings>>& materialKeys();
const std::vector<FieldSpec<ThermalSettings>>& thermalKeys();
const std::vector<FieldSpec<SurfaceLoss>>& surfaceLossKeys();

/// Directory of the shipped presets: $MOLTEN_MATERIALS_DIR if set, else the source tree's materials/.
std::string materialsDirectory();
/// Names of the presets found there (file names without .json), sorted.
std::vector<std::string> materialPresetNames();

/// Reads a material object: {"preset": name, ...overrides} or a complete material without a
/// preset. Preset errors name the preset file; override and consistency errors name r's file and
/// key path. Throws SettingsError.
MaterialSettings readMaterial(const ObjectReader& r);

/// Reads the "thermal" section. model: the scene's model type (coefficient curves are per model).
/// Throws SettingsError naming the file and key path.
ThermalSettings readThermal(const ObjectReader& r, const std::string& model);

/// Markdown reference of the thermal keys (appended to `molten keys`).
std::string thermalKeyReference();

}  // namespace molten
