#pragma once
// The scalar types of the PLY format (their spec names and sized aliases), shared by the particle
// frame reader (ply.cpp) and the mesh reader (mesh_ply_read.cpp). Binary values are little-endian.
#include <cstdint>
#include <cstring>
#include <string_view>

namespace molten {

enum class PlyType { Int8, UInt8, Int16, UInt16, Int32, UInt32, Float32, Float64, Unknown };

inline PlyType plyTypeOf(std::string_view t) {
  if (t == "char" || t == "int8") return PlyType::Int8;
  if (t == "uchar" || t == "uint8") return PlyType::UInt8;
  if (t == "short" || t == "int16") return PlyType::Int16;
  if (t == "ushort" || t == "uint16") return PlyType::UInt16;
  if (t == "int" || t == "int32") return PlyType::Int32;
  if (t == "uint" || t == "uint32") return PlyType::UInt32;
  if (t == "float" || t == "float32") return PlyType::Float32;
  if (t == "double" || t == "float64") return PlyType::Float64;
  return PlyType::Unknown;
}

/// Bytes of a value of the type, 0 for Unknown.
inline std::size_t plyTypeBytes(PlyType t) {
  switch (t) {
    case PlyType::Int8: case PlyType::UInt8: return 1;
    case PlyType::Int16: case PlyType::UInt16: return 2;
    case PlyType::Int32: case PlyType::UInt32: case PlyType::Float32: return 4;
    case PlyType::Float64: return 8;
    default: return 0;
  }
}

inline bool plyTypeIsFloat(PlyType t) { return t == PlyType::Float32 || t == PlyType::Float64; }

/// The binary value at `at` (plyTypeBytes(t) bytes), by value (every PLY scalar fits a double).
inline double plyScalar(PlyType t, const char* at) {
  auto as = [&](auto v) { std::memcpy(&v, at, sizeof v); return double(v); };
  switch (t) {
    case PlyType::Int8: return as(std::int8_t{});
    case PlyType::UInt8: return as(std::uint8_t{});
    case PlyType::Int16: return as(std::int16_t{});
    case PlyType::UInt16: return as(std::uint16_t{});
    case PlyType::Int32: return as(std::int32_t{});
    case PlyType::UInt32: return as(std::uint32_t{});
    case PlyType::Float32: return as(float{});
    default: return as(double{});
  }
}

}  // namespace molten
