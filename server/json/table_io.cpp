// Format dispatch for table reading and writing.
#include "json/table_io.h"

#include "formats/astm_format.h"
#include "formats/csv_format.h"
#include "formats/file_bytes.h"
#include "formats/merl_format.h"
#include "json/table_json.h"
#include "math/errors.h"

namespace brdfmap {

BrdfTable read_table(std::string_view data, const std::string& source_name,
                     const ReadOptions& options) {
  const TableFormat format =
      options.format ? *options.format : detect_table_format(data, source_name);
  switch (format) {
    case TableFormat::csv:
      return read_csv_table(data, source_name);
    case TableFormat::json:
      return read_json_table(data, source_name);
    case TableFormat::utia:
      return read_utia_table(data, source_name, options.utia_encoding);
    case TableFormat::merl:
      return read_merl_table(data, source_name);
    case TableFormat::astm:
      return read_astm_table(data, source_name);
  }
  throw InvalidArgument("read_table: unknown table format");
}

BrdfTable read_table_file(const std::string& path, const ReadOptions& options) {
  return read_table(read_file_bytes(path), path, options);
}

std::string write_table(const BrdfTable& table, TableFormat format, const WriteOptions& options) {
  switch (format) {
    case TableFormat::csv:
      return write_csv_table(table);
    case TableFormat::json:
      return write_json_table(table);
    case TableFormat::utia:
      return write_utia_table(table, options.utia_encoding);
    case TableFormat::astm:
      return write_astm_table(table);
    case TableFormat::merl:
      throw InvalidArgument("the merl format is read only; write csv, json, utia or astm");
  }
  throw InvalidArgument("write_table: unknown table format");
}

void write_table_file(const BrdfTable& table, const std::string& path,
                      std::optional<TableFormat> format, const WriteOptions& options) {
  if (!format) format = format_from_extension(path);
  if (!format) {
    throw InvalidArgument("cannot tell the output format of '" + path +
                          "' from its extension (.csv, .json, .bin, .astm); name it explicitly");
  }
  const std::string bytes = write_table(table, *format, options);
  write_file_bytes(path, bytes);
}

}  // namespace brdfmap
