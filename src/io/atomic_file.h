#pragma once
// Output files are written atomically: a temporary name in the same directory, then rename.
// A reader (or a crash) never sees a half-written frame. Files are read whole with readFileBytes.
#include <cstddef>
#include <string>
#include <string_view>

#include "core/result.h"

namespace molten {

Status writeFileAtomic(const std::string& path, std::string_view bytes);

/// For writers that need a file name of their own (OpenVDB): write to temporaryPath(path), then
/// commitTemporary moves it over path (or removes it and reports why).
std::string temporaryPath(const std::string& path);
Status commitTemporary(const std::string& temporary, const std::string& path);

/// The whole file, or an error naming it (missing, unreadable, or larger than maxBytes).
Result<std::string> readFileBytes(const std::string& path, std::size_t maxBytes = ~std::size_t(0));

}  // namespace molten
