// Whole-file reads (readFileBytes): the bytes as written, and errors that name the file.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <string>

#include "io/atomic_file.h"

namespace molten {
namespace {
namespace fs = std::filesystem;

TEST(FileBytes, ReadsBackWhatWasWrittenIncludingZeroBytes) {
  const std::string path = (fs::temp_directory_path() / ("molten_file_bytes_" + std::to_string(::getpid()))).string();
  const std::string bytes("a\0b\r\n\xff", 6);
  ASSERT_TRUE(writeFileAtomic(path, bytes).ok());
  auto back = readFileBytes(path);
  ASSERT_TRUE(back.ok()) << back.error().message;
  EXPECT_EQ(*back, bytes);
  EXPECT_TRUE(readFileBytes(path, 6).ok());
  auto big = readFileBytes(path, 5);
  ASSERT_FALSE(big.ok());
  EXPECT_NE(big.error().message.find(path), std::string::npos);
  EXPECT_NE(big.error().message.find("6 bytes"), std::string::npos);
  fs::remove(path);
  auto missing = readFileBytes(path);
  ASSERT_FALSE(missing.ok());
  EXPECT_NE(missing.error().message.find(path), std::string::npos);
}

}  // namespace
}  // namespace molten
