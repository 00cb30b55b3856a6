// UTIA BRDF database files (.bin), docs/method.md section 4.
//
// No header; exactly 1,990,656 bytes = 3 channels x 82,944 float64 little-endian values,
// layout [channel R,G,B][theta_i][phi_i][theta_v][phi_v] with phi_v fastest:
//   index = c * 82944 + 288 * (48 * i_theta_i + i_phi_i) + 48 * i_theta_v + i_phi_v,
// theta in {0, 15, ..., 75} deg, phi in {0, 7.5, ..., 352.5} deg. That is exactly the
// RegularGrid order, so a UTIA table is always gridded (table.grid = utia_grid()).
//
// Value encoding: readers of this database disagree on what the stored numbers mean, so the
// choice is explicit and recorded in metadata["encoding"]:
//   linear       (the DEFAULT) values are taken as stored. No silent transform: what the file
//                says is what the table holds.
//   srgb         each value is sRGB-decoded: v <= 0.04045 ? v / 12.92 : ((v + 0.055) / 1.055)^2.4
//   utia_scaled  v / 140, then sRGB-decoded, then x 100 (the variant one published reader uses)
// Decoding is odd-symmetric for negative values (decode(-v) = -decode(v)).
//
// Validation: exact size; every value finite or NaN (an infinity is a FormatError naming its
// byte offset). NaN in any channel makes the sample missing (all its channels NaN; the count of
// NaN values goes to metadata["source_nan_count"]). Negative values are KEPT: they are real
// detector readings (noise around a dark level), not "no data"; their count goes to
// metadata["negative_count"] so callers can decide.
//
// Writing: the table must be gridded on the UTIA grid (else InvalidArgument). Missing samples
// are written as NaN in all three channels; one-channel tables repeat the value. The writer
// applies the inverse of the chosen encoding. Exactness: linear round trips are bit-exact
// (table -> bytes -> table, and bytes -> table -> bytes except that NaN payloads become the
// canonical quiet NaN and a sample with one NaN channel comes back NaN in all three); srgb and
// utia_scaled round trips go through pow() and agree to a few ulps (relative 1e-14), not bit
// for bit.
#pragma once

#include <string>
#include <string_view>

#include "table/brdf_table.h"

namespace brdfmap {

/// How UTIA .bin values map to linear BRDF values (see the file comment). Default linear.
enum class UtiaEncoding { linear, srgb, utia_scaled };

/// "linear", "srgb", "utia_scaled".
std::string to_string(UtiaEncoding encoding);

/// Parses an encoding name (case-insensitive). Throws InvalidArgument listing the names.
UtiaEncoding parse_utia_encoding(std::string_view name);

/// Size of a UTIA .bin file in bytes (3 * 82944 * 8).
constexpr std::size_t kUtiaFileBytes = 1990656;

/// Parses UTIA bytes from memory. Throws FormatError (wrong size, infinite value).
BrdfTable read_utia_table(std::string_view data, const std::string& source_name,
                          UtiaEncoding encoding = UtiaEncoding::linear);

/// read_utia_table on the bytes of a file (std::runtime_error when it cannot be read).
BrdfTable read_utia_table_file(const std::string& path,
                               UtiaEncoding encoding = UtiaEncoding::linear);

/// The 1,990,656 bytes of a UTIA file holding `table`. Throws InvalidArgument unless the
/// table is gridded on the UTIA grid with 82,944 samples.
std::string write_utia_table(const BrdfTable& table, UtiaEncoding encoding = UtiaEncoding::linear);

/// sRGB decoding of one value, odd-symmetric for negatives.
double srgb_to_linear(double encoded);
/// sRGB encoding of one value, the inverse of srgb_to_linear.
double linear_to_srgb(double linear);

}  // namespace brdfmap
