// The JSON table codec plugged into core's format dispatch.
#include "json/table_io.h"

#include "json/table_json.h"

namespace brdfmap {

BrdfTable read_table(std::string_view data, const std::string& source_name,
                     const ReadOptions& options) {
  return read_any_table(data, source_name, options, &read_json_table);
}

BrdfTable read_table_file(const std::string& path, const ReadOptions& options) {
  return read_any_table_file(path, options, &read_json_table);
}

std::string write_table(const BrdfTable& table, TableFormat format, const WriteOptions& options) {
  return write_any_table(table, format, options, &write_json_table);
}

void write_table_file(const BrdfTable& table, const std::string& path,
                      std::optional<TableFormat> format, const WriteOptions& options) {
  write_any_table_file(table, path, format, options, &write_json_table);
}

}  // namespace brdfmap
