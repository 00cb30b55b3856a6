// Format dispatch for table reading and writing.
#include "json/table_io.h"

#include "formats/astm_format.h"
#include "formats/csv_format.h"
#include "formats/file_bytes.h"
#include "formats/merl_format.h"
#include "formats/pointer_file.h"
#include "json/table_json.h"
#include "math/errors.h"
#include "table/table_isotropy.h"

namespace brdfmap {

namespace {

BrdfTable read_in_format(std::string_view data, const std::string& source_name,
                         TableFormat format, const ReadOptions& options) {
  if (options.channels == ChannelMode::spectral && format != TableFormat::astm) {
    throw InvalidArgument("channel mode spectral applies to ASTM files (their VARS line names "
                          "the value columns by wavelength); " + source_name + " is " +
                          to_string(format));
  }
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
      return read_astm_table(data, source_name, options.channels);
  }
  throw InvalidArgument("read_table: unknown table format");
}

}  // namespace

BrdfTable read_table(std::string_view data, const std::string& source_name,
                     const ReadOptions& options) {
  // Why here as well as in the readers: a pointer given with --format json or detected by
  // extension should be named as such by every path.
  reject_pointer_file(data, source_name);
  const TableFormat format =
      options.format ? *options.format : detect_table_format(data, source_name);
  BrdfTable table = read_in_format(data, source_name, format, options);
  mark_isotropy(table, options.isotropic);
  return table;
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
