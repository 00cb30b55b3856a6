// The BRDF table file formats brdfmap reads and writes, and how a format is recognised.
#pragma once

#include <optional>
#include <string>
#include <string_view>

namespace brdfmap {

/// A table file format. Names (to_string / parse_table_format): csv, json, utia, merl, astm, rgl.
enum class TableFormat {
  csv,   ///< theta_i,phi_i,theta_o,phi_o,r,g,b (degrees) or ...,value; see csv_format.h
  json,  ///< {"samples": [[theta_i, phi_i, theta_o, phi_o, r, g, b], ...]};
         ///< server/json/table_json.h
  utia,  ///< UTIA BRDF database .bin (1,990,656 bytes of float64); see utia_format.h
  merl,  ///< MERL isotropic .binary (half/difference layout); see merl_format.h (read only)
  astm,  ///< ASTM E1392-style goniometer text (radians); see astm_format.h
  rgl,   ///< RGL material database tensor file .bsdf (Dupuy and Jakob 2018); see
         ///< rgl_format.h (read only as a table; export/rgl_writer.h writes fits)
};

/// The lower-case name of a format.
std::string to_string(TableFormat format);

/// Parses a format name (case-insensitive; "bin" is accepted for utia, "binary" for merl,
/// "bsdf" for rgl).
/// Throws InvalidArgument listing the valid names.
TableFormat parse_table_format(std::string_view name);

/// The format implied by a file name's extension (.csv, .json, .bin, .binary, .astm, .bsdf), if any.
std::optional<TableFormat> format_from_extension(std::string_view path);

/// Recognises a format by content and size, in this order (a Git LFS pointer is rejected
/// first with a FormatError saying what it is): the 12 bytes "tensor_file\0" -> rgl;
///   when the first 512 bytes are text: first non-blank character '{' -> json; a header line
///   whose key is NUM_POINTS or VARS before the first data row -> astm; first non-comment
///   line starting with "theta_i" -> csv; then exactly 1,990,656 bytes -> utia; >= 12 bytes starting with int32 90, 90, 180
///   -> merl; otherwise the extension of `source_name`. Throws FormatError naming
/// `source_name` and what each format would need when nothing matches.
TableFormat detect_table_format(std::string_view data, const std::string& source_name);

}  // namespace brdfmap
