#pragma once
// Little-endian binary streams of trivially copyable values and arrays (checkpoints, model state).
#include <algorithm>
#include <cstdint>
#include <cstring>
#include <functional>
#include <span>
#include <string>
#include <string_view>
#include <type_traits>
#include <utility>
#include <vector>

namespace molten {

/// Appends to `out`, or, given a sink, hands the bytes to it in chunks of about kChunk (a
/// checkpoint streamed to its file holds no copy of the state in memory). Call flush() at the end.
class ByteWriter {
 public:
  using Sink = std::function<void(std::string_view)>;
  static constexpr std::size_t kChunk = std::size_t(1) << 18;
  ByteWriter() = default;
  explicit ByteWriter(Sink sink) : sink_(std::move(sink)) {}
  /// A writer that keeps no bytes and only counts them (size()).
  static ByteWriter counter() {
    ByteWriter w;
    w.counting_ = true;
    return w;
  }
  template <class T>
  void pod(const T& v) {
    static_assert(std::is_trivially_copyable_v<T>);
    put(reinterpret_cast<const char*>(&v), sizeof(T));
  }
  template <class T>
  void array(std::span<const T> v) {
    pod<std::uint64_t>(v.size());
    put(reinterpret_cast<const char*>(v.data()), v.size_bytes());
  }
  void text(const std::string& s) { array<char>({s.data(), s.size()}); }
  /// Hands what is buffered to the sink (without a sink, the bytes stay in out).
  void flush() {
    if (!sink_ || out.empty()) return;
    sunk_ += out.size();
    sink_(out);
    out.clear();
  }
  /// Bytes written so far (to out and to the sink).
  std::uint64_t size() const { return sunk_ + out.size(); }
  std::string out;

 private:
  void put(const char* data, std::size_t n) {
    if (counting_) {
      sunk_ += n;
      return;
    }
    if (!sink_) {
      out.append(data, n);
      return;
    }
    if (n >= kChunk) {  // a large array goes to the sink as it lies in memory
      flush();
      sink_({data, n});
      sunk_ += n;
      return;
    }
    if (out.size() + n > kChunk) flush();  // the buffer never grows past one chunk
    out.append(data, n);
  }
  Sink sink_;
  std::uint64_t sunk_ = 0;
  bool counting_ = false;
};

class ByteReader {
 public:
  explicit ByteReader(std::string_view in) : in_(in) {}
  template <class T>
  bool pod(T& v) {
    if (in_.size() - at_ < sizeof(T)) return false;
    std::memcpy(&v, in_.data() + at_, sizeof(T));
    at_ += sizeof(T);
    return true;
  }
  template <class T>
  bool array(std::vector<T>& v) {
    std::uint64_t n = 0;
    if (!pod(n) || n > (in_.size() - at_) / std::max<std::size_t>(sizeof(T), 1)) return false;
    v.resize(n);
    // An empty vector's data() may be null, and memcpy's pointers must not be even for 0 bytes.
    if (n > 0) std::memcpy(v.data(), in_.data() + at_, n * sizeof(T));
    at_ += n * sizeof(T);
    return true;
  }
  bool done() const { return at_ == in_.size(); }

 private:
  std::string_view in_;
  std::size_t at_ = 0;
};

}  // namespace molten
