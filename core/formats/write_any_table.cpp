#include "formats/write_any_table.h"

#include "formats/astm_format.h"
#include "formats/csv_format.h"
#include "formats/file_bytes.h"
#include "math/errors.h"

namespace brdfmap {

std::string write_any_table(const BrdfTable& table, TableFormat format,
                            const WriteOptions& options, JsonTableWriter json) {
  switch (format) {
    case TableFormat::csv:
      return write_csv_table(table);
    case TableFormat::json:
      if (!json) {
        throw InvalidArgument("this writer was given no JSON encoder (write JSON tables "
                              "through the JSON layer)");
      }
      return json(table);
    case TableFormat::utia:
      return write_utia_table(table, options.utia_encoding);
    case TableFormat::astm:
      return write_astm_table(table);
    case TableFormat::merl:
      throw InvalidArgument("the merl format is read only; write csv, json, utia or astm");
    case TableFormat::rgl:
      throw InvalidArgument("the rgl format is read only as a table (a fit is written as a "
                            ".bsdf file by export --to rgl); write csv, json, utia or astm");
  }
  throw InvalidArgument("write_any_table: unknown table format");
}

void write_any_table_file(const BrdfTable& table, const std::string& path,
                          std::optional<TableFormat> format, const WriteOptions& options,
                          JsonTableWriter json) {
  if (!format) format = format_from_extension(path);
  if (!format) {
    throw InvalidArgument("cannot tell the output format of '" + path +
                          "' from its extension (.csv, .json, .bin, .astm); name it explicitly");
  }
  write_file_bytes(path, write_any_table(table, *format, options, json));
}

}  // namespace brdfmap
