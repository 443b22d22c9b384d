#pragma once
// Key table of the SPH model ("model": {"type": "sph", ...}): one table drives the parser, range
// validation and the generated key reference, as clavetKeys() does for Clavet.
#include <vector>

#include "io/strict_json.h"
#include "models/sph.h"

namespace molten {

const std::vector<FieldSpec<SphSettings>>& sphKeys();

/// Reads a sph model section into s with the scene-derived defaults: particle_spacing and density
/// from the scene, radius 2 particle spacings. With a thermal section (thermal true) mu(T) and tau0(T)
/// come from thermal.material per particle, so "viscosity" and "yield_stress" here are errors that
/// name both keys. Errors are thrown as SettingsError naming the key.
void readSphModel(const ObjectReader& r, int dimension, double particleSpacing, double density, bool thermal,
                  SphSettings& s);

}  // namespace molten
