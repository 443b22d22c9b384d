// Checkpoint byte streams (core/byte_stream.h): round trips, truncation, and empty arrays.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdint>
#include <span>
#include <string_view>
#include <string>
#include <vector>

#include "core/byte_stream.h"

namespace molten {
namespace {

TEST(ByteStream, ValuesAndArraysRoundTrip) {
  ByteWriter w;
  w.pod<std::uint32_t>(7u);
  const std::vector<double> x{1.5, -2.25, 3.0};
  w.array<double>(x);
  w.text("lava");
  ByteReader r(w.out);
  std::uint32_t seven = 0;
  std::vector<double> y;
  std::vector<char> text;
  ASSERT_TRUE(r.pod(seven));
  ASSERT_TRUE(r.array(y));
  ASSERT_TRUE(r.array(text));
  EXPECT_EQ(seven, 7u);
  EXPECT_EQ(y, x);
  EXPECT_EQ(std::string(text.begin(), text.end()), "lava");
  EXPECT_TRUE(r.done());
}

// A writer with a sink (a checkpoint streamed to its file) hands over the same bytes as one that
// keeps them, in chunks: small values buffered, arrays of a chunk or more passed through whole.
TEST(ByteStream, SinkReceivesTheSameBytesInChunks) {
  std::vector<double> big(ByteWriter::kChunk / sizeof(double) + 3, 0.0);
  for (std::size_t k = 0; k < big.size(); ++k) big[k] = double(k) * 0.5;
  auto write = [&](ByteWriter& w) {
    for (std::uint32_t k = 0; k < ByteWriter::kChunk / 10; ++k) w.pod(k);  // 0.4 chunk of small values
    w.array<double>(big);
    w.text("crust");
    w.array<double>(std::span<const double>(big.data(), 1000));
  };
  ByteWriter memory;
  write(memory);
  std::string sunk;
  std::size_t calls = 0, largest = 0;
  ByteWriter streamed([&](std::string_view b) {
    sunk.append(b);
    ++calls;
    largest = std::max(largest, b.size());
  });
  write(streamed);
  EXPECT_EQ(streamed.size(), memory.out.size());
  streamed.flush();
  EXPECT_TRUE(streamed.out.empty());
  EXPECT_TRUE(sunk == memory.out);
  EXPECT_EQ(calls, 3u);  // the small values before the big array, the array, the rest
  EXPECT_EQ(largest, big.size() * sizeof(double));
}

// Small values and arrays below a chunk never grow the buffer past one chunk (a checkpoint holds
// at most that much besides the state), and a counter keeps no bytes at all.
TEST(ByteStream, BufferStaysWithinAChunkAndACounterKeepsNothing) {
  const std::vector<float> medium(ByteWriter::kChunk / 5, 1.5f);  // 0.8 chunk: buffered, not passed through
  auto write = [&](ByteWriter& w) {
    for (std::uint32_t k = 0; k < 3 * ByteWriter::kChunk / 10; ++k) w.pod(k);  // 1.2 chunks of small values
    w.array<float>(medium);
    w.array<float>(medium);
  };
  ByteWriter memory;
  write(memory);
  std::string sunk;
  std::size_t largest = 0;
  ByteWriter streamed([&](std::string_view b) {
    sunk.append(b);
    largest = std::max(largest, b.size());
  });
  write(streamed);
  streamed.flush();
  EXPECT_TRUE(sunk == memory.out);
  EXPECT_LE(largest, ByteWriter::kChunk);
  EXPECT_GT(largest, ByteWriter::kChunk / 2);
  ByteWriter count = ByteWriter::counter();
  write(count);
  EXPECT_EQ(count.size(), memory.out.size());
  EXPECT_TRUE(count.out.empty());
}

// Every --resume read empty arrays (a model without springs, a scene without attributes) into
// empty vectors: memcpy(nullptr, ..., 0) is undefined (UBSan: "null pointer passed as argument 1").
// This test fails in the sanitizer build (scripts/sanitize.sh) without the n > 0 guard.
TEST(ByteStream, EmptyArrayIntoEmptyVector) {
  ByteWriter w;
  w.array<float>(std::vector<float>{});
  w.pod<std::uint8_t>(9);
  ByteReader r(w.out);
  std::vector<float> v;
  ASSERT_TRUE(r.array(v));
  EXPECT_TRUE(v.empty());
  std::uint8_t nine = 0;
  ASSERT_TRUE(r.pod(nine));
  EXPECT_EQ(nine, 9);
  EXPECT_TRUE(r.done());
}

TEST(ByteStream, TruncatedOrOversizedArraysAreRefused) {
  ByteWriter w;
  w.array<double>(std::vector<double>{1.0, 2.0});
  const std::string cut = w.out.substr(0, w.out.size() - 1);
  ByteReader r(cut);
  std::vector<double> v;
  EXPECT_FALSE(r.array(v));
  ByteWriter huge;
  huge.pod<std::uint64_t>(~std::uint64_t{0});  // a corrupt length: more elements than bytes left
  ByteReader h(huge.out);
  EXPECT_FALSE(h.array(v));
}

}  // namespace
}  // namespace molten
