// Writing a BRDF table in any format brdfmap writes: dispatch to the writers of core/formats.
// As for reading (read_any_table.h), the JSON writer lives outside core and is passed in.
#pragma once

#include <optional>
#include <string>

#include "formats/table_format.h"
#include "formats/utia_format.h"
#include "table/brdf_table.h"

namespace brdfmap {

/// How write_any_table encodes its output.
struct WriteOptions {
  /// Value encoding written to UTIA files (the writer applies the inverse). Default linear.
  UtiaEncoding utia_encoding = UtiaEncoding::linear;
};

/// Writes a JSON table (server/json/table_json.h provides one).
using JsonTableWriter = std::string (*)(const BrdfTable& table);

/// The bytes of `table` in `format`: csv, json, utia or astm. Throws InvalidArgument for merl
/// (read only), for json when `json` is null, or for a table the format cannot hold (UTIA
/// needs the UTIA grid; ASTM needs an observed sample).
std::string write_any_table(const BrdfTable& table, TableFormat format,
                            const WriteOptions& options = {}, JsonTableWriter json = nullptr);

/// write_any_table to a file. The format defaults to the one implied by the path's extension
/// (InvalidArgument when there is none). Throws std::runtime_error when the file cannot be
/// written.
void write_any_table_file(const BrdfTable& table, const std::string& path,
                          std::optional<TableFormat> format = std::nullopt,
                          const WriteOptions& options = {}, JsonTableWriter json = nullptr);

}  // namespace brdfmap
