// CSV BRDF tables, angles in degrees.
//
//   # comment (a '#' starts a comment anywhere on a line; blank lines are ignored)
//   # meta KEY=VALUE          (optional metadata lines, written and read back by brdfmap)
//   theta_i,phi_i,theta_o,phi_o,r,g,b       (or theta_i,phi_i,theta_o,phi_o,value: one channel)
//   30,0,30,180,0.12,0.10,0.08
//   30,0,45,180,nan,nan,nan                (nan in any value column: the sample is missing)
//
// Validation: the header must be one of the two above (names case-insensitive, spaces around
// fields allowed); every row has exactly the header's number of fields; angles are finite
// numbers with theta in [0, 90] and phi in [-360, 360] (wrapped into [0, 360)); values are
// finite numbers or nan; at least one data row. Errors are FormatError naming the source,
// the line, the field and what was expected.
//
// Layout: when the rows lie on a regular 4-D grid (find_regular_grid in table/table_grid.h:
// every row a node, no duplicates, at least half the nodes present) the table is gridded:
// samples in RegularGrid order, absent nodes added as missing. Otherwise the rows stay
// scattered in file order.
#pragma once

#include <string>
#include <string_view>

#include "table/brdf_table.h"

namespace brdfmap {

/// Parses a CSV table from memory. `source_name` names the input in error messages and in
/// metadata["source_file"]. Throws FormatError.
BrdfTable read_csv_table(std::string_view data, const std::string& source_name);

/// read_csv_table on the bytes of a file (std::runtime_error when it cannot be read).
BrdfTable read_csv_table_file(const std::string& path);

/// Writes every sample (missing ones as nan) in table order, 7 columns for RGB tables and 5
/// for one-channel tables, metadata as "# meta" lines. Values print as the shortest text that
/// parses back to the same double, angles as the degrees that convert back to the same
/// radians, so read_csv_table(write_csv_table(t)) reproduces t's samples bit for bit.
std::string write_csv_table(const BrdfTable& table);

}  // namespace brdfmap
