#include "io/atomic_file.h"

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <fcntl.h>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <unistd.h>

#include <fmt/format.h>

namespace molten {

std::string temporaryPath(const std::string& path) { return fmt::format("{}.tmp{}", path, ::getpid()); }

Status commitTemporary(const std::string& temporary, const std::string& path) {
  if (std::rename(temporary.c_str(), path.c_str()) == 0) return okStatus();
  const int err = errno;
  ::unlink(temporary.c_str());
  return Error{fmt::format("{}: cannot finish write ({})", path, std::strerror(err))};
}

FileWriter::FileWriter(const std::string& file, std::string name) : name_(name.empty() ? file : std::move(name)) {
  fd_ = ::open(file.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd_ < 0) error_ = fmt::format("cannot write ({})", std::strerror(errno));
}

FileWriter::~FileWriter() {
  if (fd_ >= 0) ::close(fd_);
}

void FileWriter::write(std::string_view bytes) {
  if (fd_ < 0 || !error_.empty()) return;
  std::size_t done = 0;
  while (done < bytes.size()) {
    const ssize_t w = ::write(fd_, bytes.data() + done, bytes.size() - done);
    if (w < 0) {
      if (errno == EINTR) continue;
      error_ = fmt::format("write failed ({})", std::strerror(errno));
      return;
    }
    done += std::size_t(w);
  }
}

Status FileWriter::close() {
  if (fd_ >= 0) {
    if (::close(fd_) != 0 && error_.empty()) error_ = fmt::format("cannot finish write ({})", std::strerror(errno));
    fd_ = -1;
  }
  if (!error_.empty()) return Error{fmt::format("{}: {}", name_, error_)};
  return okStatus();
}

Status writeFileAtomic(const std::string& path, std::string_view bytes) {
  return writeFileAtomic(path, [&](FileWriter& file) { file.write(bytes); });
}

Status writeFileAtomic(const std::string& path, const std::function<void(FileWriter&)>& produce) {
  const std::string tmp = temporaryPath(path);
  FileWriter file(tmp, path);
  produce(file);
  if (Status s = file.close(); !s) {
    ::unlink(tmp.c_str());
    return s;
  }
  return commitTemporary(tmp, path);
}

Result<std::string> readFileBytes(const std::string& path, std::size_t maxBytes) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) return Error{fmt::format("{}: a directory, not a file", path)};
  std::ifstream in(path, std::ios::binary | std::ios::ate);
  if (!in) return Error{fmt::format("{}: cannot open file for reading", path)};
  const std::streamoff end = in.tellg();
  if (end >= 0 && std::size_t(end) > maxBytes)
    return Error{fmt::format("{}: the file is {} bytes, over the limit of {:.0f} MiB", path, end,
                             double(maxBytes) / (1024.0 * 1024.0))};
  in.seekg(0);
  std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (in.bad()) return Error{fmt::format("{}: read failed", path)};
  return bytes;
}

}  // namespace molten
