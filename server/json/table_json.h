// JSON BRDF tables, angles in degrees:
//
//   {"samples": [[theta_i, phi_i, theta_o, phi_o, r, g, b], ...],   (or 5-element rows: one
//    "metadata": {"key": "value", ...}}                             channel; null = missing)
//
// Strict validation: the document is an object with the keys "samples" (required, a non-empty
// array) and "metadata" (optional, an object whose values are strings, numbers or booleans;
// numbers and booleans are kept as their JSON text); any other key is a FormatError. Every row
// is an array of 5 or 7 elements, all rows the same length as the first; angles are numbers
// (null is not allowed in an angle) with theta in [0, 90] and phi in [-360, 360] (wrapped);
// values are numbers or null (a null in any channel makes the sample missing). Errors are
// FormatError naming the source, the row index / element / key, and what was expected;
// syntax errors name the byte offset.
//
// Layout: like CSV, rows on a regular grid become a gridded table (table/table_grid.h).
#pragma once

#include <string>
#include <string_view>

#include "table/brdf_table.h"

namespace brdfmap {

/// Parses a JSON table from memory. Throws FormatError.
BrdfTable read_json_table(std::string_view data, const std::string& source_name);

/// read_json_table on the bytes of a file (std::runtime_error when it cannot be read).
BrdfTable read_json_table_file(const std::string& path);

/// The JSON text of `table` (one row per line, metadata as strings, missing values null).
/// Numbers print as the shortest text that parses back to the same double and angles as the
/// degrees that convert back to the same radians: read_json_table(write_json_table(t))
/// reproduces the samples bit for bit.
std::string write_json_table(const BrdfTable& table);

}  // namespace brdfmap
