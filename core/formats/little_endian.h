// Little-endian scalars of the binary table formats (UTIA .bin, MERL .binary), read and
// written byte by byte so the result does not depend on the host's byte order.
#pragma once

#include <cstdint>
#include <cstring>

namespace brdfmap {

/// The int32 stored little-endian at `bytes` (4 bytes).
inline std::int32_t read_int32_le(const char* bytes) {
  std::uint32_t bits = 0;
  for (int b = 3; b >= 0; --b) bits = (bits << 8) | static_cast<unsigned char>(bytes[b]);
  std::int32_t value = 0;
  std::memcpy(&value, &bits, sizeof(value));
  return value;
}

/// The float64 stored little-endian at `bytes` (8 bytes).
inline double read_float64_le(const char* bytes) {
  std::uint64_t bits = 0;
  for (int b = 7; b >= 0; --b) bits = (bits << 8) | static_cast<unsigned char>(bytes[b]);
  double value = 0.0;
  std::memcpy(&value, &bits, sizeof(value));
  return value;
}

/// Stores `value` little-endian at `bytes` (4 bytes).
inline void write_int32_le(std::int32_t value, char* bytes) {
  std::uint32_t bits = 0;
  std::memcpy(&bits, &value, sizeof(bits));
  for (int b = 0; b < 4; ++b) {
    bytes[b] = static_cast<char>(bits & 0xffu);
    bits >>= 8;
  }
}

/// Stores `value` little-endian at `bytes` (8 bytes).
inline void write_float64_le(double value, char* bytes) {
  std::uint64_t bits = 0;
  std::memcpy(&bits, &value, sizeof(bits));
  for (int b = 0; b < 8; ++b) {
    bytes[b] = static_cast<char>(bits & 0xffu);
    bits >>= 8;
  }
}

}  // namespace brdfmap
