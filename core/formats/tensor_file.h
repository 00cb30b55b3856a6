// The tensor file container of the RGL material database (Dupuy and Jakob 2018, "An Adaptive
// Parameterization for Efficient Material Acquisition and Rendering"): named n-dimensional
// arrays, as Mitsuba 3 (TensorFile) and pbrt-v4 (the measured material) read them.
//
// Layout, little-endian:
//   12 bytes "tensor_file\0", 2 bytes version (1, 0), uint32 field count, then per field:
//   uint16 name length, the name, uint16 rank, uint8 element type, uint64 byte offset of the
//   data, rank x uint64 shape. The data of each field is elsewhere in the file, at its offset,
//   row-major (last index fastest).
// Element types (Mitsuba's Struct type codes): 1 uint8, 2 int8, 3 uint16, 4 int16, 5 uint32,
// 6 int32, 7 uint64, 8 int64, 9 float16, 10 float32, 11 float64.
//
// Validation: magic, version, every header entry inside the file, a known type, a nonzero
// shape whose byte size fits inside the file from its offset, names unique. Errors name the
// file, the field and the byte offset.
#pragma once

#include <cstddef>
#include <cstdint>
#include <map>
#include <string>
#include <string_view>
#include <vector>

namespace brdfmap {

/// Element type codes of a tensor field.
enum class TensorType : std::uint8_t {
  uint8 = 1, int8 = 2, uint16 = 3, int16 = 4, uint32 = 5, int32 = 6,
  uint64 = 7, int64 = 8, float16 = 9, float32 = 10, float64 = 11,
};

/// Size of one element of `type` in bytes.
std::size_t tensor_type_bytes(TensorType type);

/// One named array. `data` points into the buffer the file was parsed from (reading) or holds
/// the bytes to write (writing).
struct TensorField {
  TensorType type = TensorType::float32;
  std::vector<std::uint64_t> shape;
  std::string_view data;

  std::size_t element_count() const;
  /// Element `i` as a double (float16 decoded; integers converted). Needs i < element_count().
  double value(std::size_t i) const;
};

/// The fields of a tensor file by name.
using TensorFields = std::map<std::string, TensorField>;

/// True when `data` starts with the tensor file magic "tensor_file\0".
bool is_tensor_file(std::string_view data);

/// Parses the header of a tensor file held in memory (the fields point into `data`, which must
/// outlive them). Throws FormatError naming `source_name`.
TensorFields parse_tensor_file(std::string_view data, const std::string& source_name);

/// A field to write: its name, type, shape and its data, already little-endian.
struct TensorFieldBytes {
  std::string name;
  TensorType type = TensorType::float32;
  std::vector<std::uint64_t> shape;
  std::string bytes;
};

/// The bytes of a tensor file holding `fields` in the given order, each field's data aligned
/// to 8 bytes (as Mitsuba's tensor_io writes them). Throws InvalidArgument when a field's byte
/// count does not match its shape and type.
std::string tensor_file_bytes(const std::vector<TensorFieldBytes>& fields);

/// Little-endian float32 bytes of `values`.
std::string float32_bytes(const std::vector<float>& values);

}  // namespace brdfmap
