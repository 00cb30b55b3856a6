#include "formats/utia_format.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>

#include "formats/file_bytes.h"
#include "formats/little_endian.h"
#include "formats/pointer_file.h"
#include "math/errors.h"
#include "table/table_grid.h"

namespace brdfmap {
namespace {

constexpr std::size_t kCellsPerChannel = 82944;

double decode(double stored, UtiaEncoding encoding) {
  switch (encoding) {
    case UtiaEncoding::linear:
      return stored;
    case UtiaEncoding::srgb:
      return srgb_to_linear(stored);
    case UtiaEncoding::utia_scaled:
      return srgb_to_linear(stored / 140.0) * 100.0;
  }
  return stored;
}

double encode(double linear, UtiaEncoding encoding) {
  switch (encoding) {
    case UtiaEncoding::linear:
      return linear;
    case UtiaEncoding::srgb:
      return linear_to_srgb(linear);
    case UtiaEncoding::utia_scaled:
      return linear_to_srgb(linear / 100.0) * 140.0;
  }
  return linear;
}

}  // namespace

double srgb_to_linear(double encoded) {
  // Odd extension: negative detector readings keep their sign and magnitude ordering.
  if (encoded < 0.0) return -srgb_to_linear(-encoded);
  return encoded <= 0.04045 ? encoded / 12.92 : std::pow((encoded + 0.055) / 1.055, 2.4);
}

double linear_to_srgb(double linear) {
  if (linear < 0.0) return -linear_to_srgb(-linear);
  return linear <= 0.0031308 ? linear * 12.92 : 1.055 * std::pow(linear, 1.0 / 2.4) - 0.055;
}

std::string to_string(UtiaEncoding encoding) {
  switch (encoding) {
    case UtiaEncoding::linear:
      return "linear";
    case UtiaEncoding::srgb:
      return "srgb";
    case UtiaEncoding::utia_scaled:
      return "utia_scaled";
  }
  return "unknown";
}

UtiaEncoding parse_utia_encoding(std::string_view name) {
  std::string key(name);
  std::transform(key.begin(), key.end(), key.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  if (key == "linear") return UtiaEncoding::linear;
  if (key == "srgb") return UtiaEncoding::srgb;
  if (key == "utia_scaled") return UtiaEncoding::utia_scaled;
  throw InvalidArgument("unknown UTIA value encoding '" + std::string(name) +
                        "' (expected one of linear, srgb, utia_scaled)");
}

BrdfTable read_utia_table(std::string_view data, const std::string& source_name,
                          UtiaEncoding encoding) {
  reject_pointer_file(data, source_name);
  if (data.size() != kUtiaFileBytes) {
    throw FormatError(source_name +
                      ": a UTIA .bin file has exactly 1990656 bytes "
                      "(3 channels x 82944 float64 values), got " +
                      std::to_string(data.size()) +
                      (data.size() < kUtiaFileBytes ? " (truncated?)" : ""));
  }
  const RegularGrid grid = utia_grid();
  BrdfTable table;
  table.channel_count = 3;
  table.samples.resize(kCellsPerChannel);
  std::size_t nan_values = 0;
  std::size_t negative_values = 0;
  const double nan = std::numeric_limits<double>::quiet_NaN();
  for (std::size_t a = 0; a < 6; ++a)
    for (std::size_t b = 0; b < 48; ++b)
      for (std::size_t c = 0; c < 6; ++c)
        for (std::size_t d = 0; d < 48; ++d) {
          const std::size_t cell = grid.index(a, b, c, d);
          BrdfSample& s = table.samples[cell];
          s.theta_i = grid.theta_i[a];
          s.phi_i = grid.phi_i[b];
          s.theta_o = grid.theta_o[c];
          s.phi_o = grid.phi_o[d];
          for (std::size_t channel = 0; channel < 3; ++channel) {
            const std::size_t offset = (channel * kCellsPerChannel + cell) * 8;
            const double stored = read_float64_le(data.data() + offset);
            if (std::isnan(stored)) {
              ++nan_values;
              s.missing = true;
            } else if (std::isinf(stored)) {
              throw FormatError(source_name + ": byte offset " + std::to_string(offset) +
                                " (channel " + std::to_string(channel) + ", theta_i " +
                                std::to_string(15 * a) + " deg, phi_i index " + std::to_string(b) +
                                ", theta_v " + std::to_string(15 * c) + " deg, phi_v index " +
                                std::to_string(d) +
                                "): infinite value, expected a finite number or NaN");
            } else if (stored < 0.0) {
              ++negative_values;
            }
            s.value[channel] = decode(stored, encoding);
            // Why: a finite stored value can still overflow when decoded (sRGB raises to 2.4).
            if (!std::isnan(stored) && !std::isfinite(s.value[channel])) {
              throw FormatError(source_name + ": byte offset " + std::to_string(offset) +
                                ": value " + std::to_string(stored) + " is infinite once decoded as " +
                                to_string(encoding) + ", expected a value the encoding maps to a finite number");
            }
          }
          // One NaN channel makes the sample missing: BrdfSample has one missing flag.
          if (s.missing) s.value = {nan, nan, nan};
        }
  table.grid = grid;
  table.metadata["source_format"] = "utia";
  table.metadata["source_file"] = source_name;
  table.metadata["encoding"] = to_string(encoding);
  table.metadata["source_nan_count"] = std::to_string(nan_values);
  table.metadata["negative_count"] = std::to_string(negative_values);
  return table;
}

BrdfTable read_utia_table_file(const std::string& path, UtiaEncoding encoding) {
  return read_utia_table(read_file_bytes(path), path, encoding);
}

std::string write_utia_table(const BrdfTable& table, UtiaEncoding encoding) {
  if (!table.grid || !is_utia_grid(*table.grid) || table.samples.size() != kCellsPerChannel) {
    throw InvalidArgument(
        "UTIA .bin needs a table gridded on theta 0..75 deg step 15 and phi 0..352.5 deg step "
        "7.5 (82944 samples); this table is " +
        (table.grid ? "gridded " + std::to_string(table.grid->theta_i.size()) + "x" +
                          std::to_string(table.grid->phi_i.size()) + "x" +
                          std::to_string(table.grid->theta_o.size()) + "x" +
                          std::to_string(table.grid->phi_o.size())
                    : std::string("scattered")) +
        " with " + std::to_string(table.samples.size()) + " samples");
  }
  std::string bytes(kUtiaFileBytes, '\0');
  const double nan = std::numeric_limits<double>::quiet_NaN();
  for (std::size_t cell = 0; cell < kCellsPerChannel; ++cell) {
    const BrdfSample& s = table.samples[cell];
    for (std::size_t channel = 0; channel < 3; ++channel) {
      const double linear = table.channel_count == 1 ? s.value[0] : s.value[channel];
      const double stored = s.missing ? nan : encode(linear, encoding);
      write_float64_le(stored, bytes.data() + (channel * kCellsPerChannel + cell) * 8);
    }
  }
  return bytes;
}

}  // namespace brdfmap
