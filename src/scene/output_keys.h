#pragma once
// The scene's "output" section: the keys a table can hold (directory, format and preview are
// read by scene.cpp itself: a required string, a choice, an object for the render layer).
#include <vector>

#include "core/field_spec.h"
#include "scene/scene.h"

namespace molten {

const std::vector<FieldSpec<OutputSettings>>& outputKeys();

}  // namespace molten
