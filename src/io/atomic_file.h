#pragma once
// Output files are written atomically: a temporary name in the same directory, then rename.
// A reader (or a crash) never sees a half-written frame. Files are read whole with readFileBytes.
#include <cstddef>
#include <functional>
#include <string>
#include <string_view>

#include "core/result.h"

namespace molten {

Status writeFileAtomic(const std::string& path, std::string_view bytes);

class FileWriter;
/// The same for a file written piece by piece: produce writes the bytes into the temporary file.
Status writeFileAtomic(const std::string& path, const std::function<void(FileWriter&)>& produce);

/// A file written piece by piece (a checkpoint streamed from the state, under its temporaryPath).
/// The first error is kept and reported by close(), under `name` (default: the file); later
/// writes are skipped.
class FileWriter {
 public:
  explicit FileWriter(const std::string& file, std::string name = {});
  ~FileWriter();
  FileWriter(const FileWriter&) = delete;
  FileWriter& operator=(const FileWriter&) = delete;
  void write(std::string_view bytes);
  Status close();

 private:
  std::string name_;
  int fd_ = -1;
  std::string error_;
};

/// For writers that need a file name of their own (OpenVDB): write to temporaryPath(path), then
/// commitTemporary moves it over path (or removes it and reports why).
std::string temporaryPath(const std::string& path);
Status commitTemporary(const std::string& temporary, const std::string& path);

/// The whole file, or an error naming it (missing, unreadable, or larger than maxBytes).
Result<std::string> readFileBytes(const std::string& path, std::size_t maxBytes = ~std::size_t(0));

}  // namespace molten
