// brdfmap convert IN OUT: convert a BRDF table between formats.
#include <filesystem>
#include <iostream>

#include "cli/args.h"
#include "cli/commands.h"
#include "cli/table_read_options.h"
#include "json/table_io.h"

namespace brdfmap::cli {
namespace {

const std::vector<OptionSpec> kConvertOptions = with_table_read_options({
    {"format", "NAME", "input format: csv, json, utia, merl, astm, rgl (default: detected)"},
    {"to", "NAME", "output format: csv, json, utia, astm (default: from OUT's extension)"},
    {"encoding", "NAME", "UTIA input value encoding: linear (default), srgb, utia_scaled"},
    {"out-encoding", "NAME", "UTIA output value encoding: linear (default), srgb, utia_scaled"},
});

}  // namespace

int cmd_convert(const Args& args) {
  const ParsedArgs parsed = parse_args(args, kConvertOptions);
  if (parsed.help) {
    std::cout << format_help(
        "brdfmap convert IN OUT [--format NAME] [--to NAME] [--encoding NAME] [--out-encoding "
        "NAME] [--channels MODE] [--isotropic]",
        "Reads IN (format detected by content, or --format) and writes OUT (format from --to or "
        "OUT's extension .csv .json .bin .astm). UTIA output needs a table on the UTIA grid; "
        "ASTM output leaves missing samples out; merl is read only.",
        kConvertOptions);
    return kExitOk;
  }
  if (parsed.positional.size() != 2) {
    throw UsageError("expected IN and OUT, got " + std::to_string(parsed.positional.size()) +
                     " positional arguments (see --help)");
  }
  ReadOptions read_options;
  if (parsed.has("format")) read_options.format = parse_table_format(parsed.get("format"));
  if (parsed.has("encoding"))
    read_options.utia_encoding = parse_utia_encoding(parsed.get("encoding"));
  apply_table_read_options(parsed, read_options);
  WriteOptions write_options;
  if (parsed.has("out-encoding")) {
    write_options.utia_encoding = parse_utia_encoding(parsed.get("out-encoding"));
  }
  std::optional<TableFormat> to;
  if (parsed.has("to")) to = parse_table_format(parsed.get("to"));
  const std::string& out_path = parsed.positional[1];
  if (!to && !format_from_extension(out_path)) {
    throw UsageError("cannot tell the output format of '" + out_path +
                     "' from its extension; pass --to csv|json|utia|astm");
  }
  const BrdfTable table = read_table_file(parsed.positional[0], read_options);
  const std::filesystem::path parent = std::filesystem::path(out_path).parent_path();
  if (!parent.empty()) std::filesystem::create_directories(parent);
  write_table_file(table, out_path, to, write_options);
  std::cout << "wrote " << out_path << " (" << table.size() << " samples, "
            << to_string(to ? *to : *format_from_extension(out_path)) << ")\n";
  return kExitOk;
}

}  // namespace brdfmap::cli
