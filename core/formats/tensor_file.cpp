#include "formats/tensor_file.h"

#include <cmath>
#include <cstring>
#include <limits>

#include "math/errors.h"

namespace brdfmap {
namespace {

constexpr char kMagic[12] = {'t', 'e', 'n', 's', 'o', 'r', '_', 'f', 'i', 'l', 'e', '\0'};

std::uint64_t read_unsigned_le(const char* bytes, int count) {
  std::uint64_t value = 0;
  for (int b = count - 1; b >= 0; --b) value = (value << 8) | static_cast<unsigned char>(bytes[b]);
  return value;
}

void append_unsigned_le(std::string& out, std::uint64_t value, int count) {
  for (int b = 0; b < count; ++b) {
    out.push_back(static_cast<char>(value & 0xffu));
    value >>= 8;
  }
}

double half_to_double(std::uint16_t bits) {
  const int sign = (bits >> 15) ? -1 : 1;
  const int exponent = (bits >> 10) & 0x1f;
  const int mantissa = bits & 0x3ff;
  if (exponent == 0) return sign * std::ldexp(mantissa, -24);
  if (exponent == 31) {
    return mantissa ? std::numeric_limits<double>::quiet_NaN()
                    : sign * std::numeric_limits<double>::infinity();
  }
  return sign * std::ldexp(mantissa + 1024, exponent - 25);
}

/// Reads the header entries in order, each bounded by the end of the file.
class HeaderCursor {
 public:
  HeaderCursor(std::string_view data, const std::string& source) : data_(data), source_(source) {}

  std::uint64_t take(int count, const char* what) {
    need(static_cast<std::size_t>(count), what);
    const std::uint64_t value = read_unsigned_le(data_.data() + position_, count);
    position_ += static_cast<std::size_t>(count);
    return value;
  }
  std::string_view take_bytes(std::size_t count, const char* what) {
    need(count, what);
    const std::string_view bytes = data_.substr(position_, count);
    position_ += count;
    return bytes;
  }
  std::size_t position() const { return position_; }

 private:
  void need(std::size_t count, const char* what) const {
    if (data_.size() - position_ < count) {
      throw FormatError(source_ + ": tensor file header ends at byte " +
                        std::to_string(data_.size()) + " inside the " + what + " at byte " +
                        std::to_string(position_) + " (truncated?)");
    }
  }
  std::string_view data_;
  const std::string& source_;
  std::size_t position_ = 0;
};

}  // namespace

std::size_t tensor_type_bytes(TensorType type) {
  switch (type) {
    case TensorType::uint8:
    case TensorType::int8:
      return 1;
    case TensorType::uint16:
    case TensorType::int16:
    case TensorType::float16:
      return 2;
    case TensorType::uint32:
    case TensorType::int32:
    case TensorType::float32:
      return 4;
    case TensorType::uint64:
    case TensorType::int64:
    case TensorType::float64:
      return 8;
  }
  return 0;
}

std::size_t TensorField::element_count() const {
  std::size_t count = 1;
  for (std::uint64_t extent : shape) count *= static_cast<std::size_t>(extent);
  return count;
}

double TensorField::value(std::size_t i) const {
  const std::size_t size = tensor_type_bytes(type);
  const char* at = data.data() + i * size;
  const std::uint64_t bits = read_unsigned_le(at, static_cast<int>(size));
  switch (type) {
    case TensorType::uint8:
    case TensorType::uint16:
    case TensorType::uint32:
    case TensorType::uint64:
      return static_cast<double>(bits);
    case TensorType::int8:
      return static_cast<std::int8_t>(bits);
    case TensorType::int16:
      return static_cast<std::int16_t>(bits);
    case TensorType::int32:
      return static_cast<std::int32_t>(bits);
    case TensorType::int64:
      return static_cast<double>(static_cast<std::int64_t>(bits));
    case TensorType::float16:
      return half_to_double(static_cast<std::uint16_t>(bits));
    case TensorType::float32: {
      const std::uint32_t word = static_cast<std::uint32_t>(bits);
      float f = 0.0f;
      std::memcpy(&f, &word, sizeof(f));
      return f;
    }
    case TensorType::float64: {
      double d = 0.0;
      std::memcpy(&d, &bits, sizeof(d));
      return d;
    }
  }
  return 0.0;
}

bool is_tensor_file(std::string_view data) {
  return data.size() >= sizeof(kMagic) && std::memcmp(data.data(), kMagic, sizeof(kMagic)) == 0;
}

TensorFields parse_tensor_file(std::string_view data, const std::string& source_name) {
  if (!is_tensor_file(data)) {
    throw FormatError(source_name + ": a tensor file (.bsdf) starts with the 12 bytes "
                      "\"tensor_file\\0\"");
  }
  HeaderCursor cursor(data, source_name);
  cursor.take_bytes(sizeof(kMagic), "magic");
  const std::uint64_t major = cursor.take(1, "version");
  const std::uint64_t minor = cursor.take(1, "version");
  if (major != 1 || minor != 0) {
    throw FormatError(source_name + ": tensor file version " + std::to_string(major) + "." +
                      std::to_string(minor) + " at byte 12, expected 1.0");
  }
  const std::uint64_t field_count = cursor.take(4, "field count");
  // Why a bound: every field entry takes at least 13 header bytes, so a count the file cannot
  // hold is a corrupt header, found before reserving anything for it.
  if (field_count == 0 || field_count > data.size() / 13) {
    throw FormatError(source_name + ": tensor file field count " + std::to_string(field_count) +
                      " at byte 14 is not possible in " + std::to_string(data.size()) + " bytes");
  }
  TensorFields fields;
  for (std::uint64_t k = 0; k < field_count; ++k) {
    const std::size_t entry_at = cursor.position();
    const std::size_t name_length = static_cast<std::size_t>(cursor.take(2, "field name length"));
    const std::string name(cursor.take_bytes(name_length, "field name"));
    const std::string where = source_name + ": tensor field '" + name + "' (header byte " +
                              std::to_string(entry_at) + ")";
    if (name.empty()) throw FormatError(where + " has an empty name");
    if (fields.count(name)) throw FormatError(where + " appears twice");
    const std::uint64_t rank = cursor.take(2, "field rank");
    const std::uint64_t type_code = cursor.take(1, "field type");
    const std::uint64_t offset = cursor.take(8, "field offset");
    if (type_code < 1 || type_code > 11) {
      throw FormatError(where + " has element type " + std::to_string(type_code) +
                        ", expected 1-11 (uint8 ... float64)");
    }
    if (rank == 0 || rank > 8) {
      throw FormatError(where + " has rank " + std::to_string(rank) + ", expected 1-8");
    }
    TensorField field;
    field.type = static_cast<TensorType>(type_code);
    std::uint64_t bytes = tensor_type_bytes(field.type);
    for (std::uint64_t d = 0; d < rank; ++d) {
      const std::uint64_t extent = cursor.take(8, "field shape");
      if (extent == 0 || extent > data.size() || bytes > data.size() / extent) {
        throw FormatError(where + " has shape entry " + std::to_string(extent) +
                          " (dimension " + std::to_string(d) + "), which does not fit in " +
                          std::to_string(data.size()) + " bytes");
      }
      bytes *= extent;
      field.shape.push_back(extent);
    }
    if (offset > data.size() || bytes > data.size() - offset) {
      throw FormatError(where + " needs " + std::to_string(bytes) + " bytes at offset " +
                        std::to_string(offset) + ", past the end of the " +
                        std::to_string(data.size()) + "-byte file (truncated?)");
    }
    field.data = data.substr(static_cast<std::size_t>(offset), static_cast<std::size_t>(bytes));
    fields.emplace(name, std::move(field));
  }
  return fields;
}

std::string float32_bytes(const std::vector<float>& values) {
  std::string out;
  out.reserve(values.size() * 4);
  for (float v : values) {
    std::uint32_t bits = 0;
    std::memcpy(&bits, &v, sizeof(bits));
    append_unsigned_le(out, bits, 4);
  }
  return out;
}

std::string tensor_file_bytes(const std::vector<TensorFieldBytes>& fields) {
  std::size_t header = sizeof(kMagic) + 2 + 4;
  for (const TensorFieldBytes& f : fields) header += 2 + f.name.size() + 2 + 1 + 8 + 8 * f.shape.size();
  const auto aligned = [](std::size_t at) { return (at + 7) / 8 * 8; };
  std::string out(kMagic, sizeof(kMagic));
  out.push_back(1);
  out.push_back(0);
  append_unsigned_le(out, fields.size(), 4);
  std::size_t offset = aligned(header);
  for (const TensorFieldBytes& f : fields) {
    std::size_t count = tensor_type_bytes(f.type);
    for (std::uint64_t extent : f.shape) count *= static_cast<std::size_t>(extent);
    if (f.shape.empty() || count != f.bytes.size()) {
      throw InvalidArgument("tensor field '" + f.name + "': " + std::to_string(f.bytes.size()) +
                            " bytes do not match its shape and type");
    }
    append_unsigned_le(out, f.name.size(), 2);
    out += f.name;
    append_unsigned_le(out, f.shape.size(), 2);
    out.push_back(static_cast<char>(f.type));
    append_unsigned_le(out, offset, 8);
    for (std::uint64_t extent : f.shape) append_unsigned_le(out, extent, 8);
    offset = aligned(offset + f.bytes.size());
  }
  // Why: the data of an RGL export runs to hundreds of MB; growing by doubling would hold
  // twice that for a moment.
  out.reserve(offset);
  for (const TensorFieldBytes& f : fields) {
    out.resize(aligned(out.size()), '\0');
    out += f.bytes;
  }
  return out;
}

}  // namespace brdfmap
