#pragma once
// Output files are written atomically: a temporary name in the same directory, then rename.
// A reader (or a crash) never sees a half-written frame.
#include <string>
#include <string_view>

#include "core/result.h"

namespace molten {

Status writeFileAtomic(const std::string& path, std::string_view bytes);

}  // namespace molten
