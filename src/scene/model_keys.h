#pragma once
// Key tables of the models' settings: one table per settings struct drives parsing, validation
// and the generated reference.
#include <vector>

#include "io/strict_json.h"
#include "models/clavet.h"

namespace molten {

const std::vector<FieldSpec<ClavetSettings>>& clavetKeys();
/// Reads a "clavet" model section: the table's keys, then the defaults that derive from the
/// scene (rest density measured on the lattice, collision margin half a spacing).
void readClavetModel(const ObjectReader& r, int dimension, double particleSpacing, ClavetSettings& s);

}  // namespace molten
