// Reading and writing BRDF tables in every format brdfmap knows, JSON included: core's
// read_any_table / write_any_table (formats/) with the JSON table codec of this layer plugged
// in. The CLI and the HTTP service use these.
#pragma once

#include <optional>
#include <string>
#include <string_view>

#include "formats/read_any_table.h"
#include "formats/write_any_table.h"
#include "table/brdf_table.h"

namespace brdfmap {

/// read_any_table with the JSON reader. Throws FormatError for malformed input.
BrdfTable read_table(std::string_view data, const std::string& source_name,
                     const ReadOptions& options = {});

/// read_table on the bytes of a file. Throws std::runtime_error when it cannot be read.
BrdfTable read_table_file(const std::string& path, const ReadOptions& options = {});

/// write_any_table with the JSON writer: csv, json, utia or astm.
std::string write_table(const BrdfTable& table, TableFormat format,
                        const WriteOptions& options = {});

/// write_any_table_file with the JSON writer.
void write_table_file(const BrdfTable& table, const std::string& path,
                      std::optional<TableFormat> format = std::nullopt,
                      const WriteOptions& options = {});

}  // namespace brdfmap
