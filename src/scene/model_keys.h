#pragma once
// Key tables of the models' settings: one table per settings struct drives parsing, validation
// and the generated reference.
#include <vector>

#include "io/strict_json.h"
#include "models/clavet.h"

namespace molten {

const std::vector<FieldSpec<ClavetSettings>>& clavetKeys();

}  // namespace molten
