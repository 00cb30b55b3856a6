// brdfmap info FILE: describe a BRDF table file.
#include <iostream>
#include <sstream>

#include "cli/args.h"
#include "cli/commands.h"
#include "cli/table_read_options.h"
#include "json/table_io.h"
#include "math/conventions.h"
#include "table/channel_artifact.h"
#include "table/table_summary.h"

namespace brdfmap::cli {
namespace {

const std::vector<OptionSpec> kInfoOptions = with_table_read_options({
    {"format", "NAME", "input format: csv, json, utia, merl, astm, rgl (default: detected)"},
    {"encoding", "NAME", "UTIA value encoding: linear (default), srgb, utia_scaled"},
});

std::string number(double value) {
  std::ostringstream out;
  out.precision(6);
  out << value;
  return out.str();
}

std::string degrees(const AngleRange& range) {
  return number(radians_to_degrees(range.min)) + " .. " + number(radians_to_degrees(range.max));
}

}  // namespace

int cmd_info(const Args& args) {
  const ParsedArgs parsed = parse_args(args, kInfoOptions);
  if (parsed.help) {
    std::cout << format_help("brdfmap info FILE [--format NAME] [--encoding NAME] "
                             "[--channels MODE] [--isotropic]",
                             "Reads a BRDF table and prints its format, sample count, layout, the "
                             "angular domain covered by observed samples (degrees), the missing "
                             "fraction, per-channel value ranges, negatives and NaN counts, "
                             "whether the table is isotropic and why, and how its value columns "
                             "became channels.",
                             kInfoOptions);
    return kExitOk;
  }
  if (parsed.positional.size() != 1) {
    throw UsageError("expected exactly one FILE, got " + std::to_string(parsed.positional.size()) +
                     " (see --help)");
  }
  const std::string& path = parsed.positional[0];
  ReadOptions options;
  if (parsed.has("format")) options.format = parse_table_format(parsed.get("format"));
  if (parsed.has("encoding")) options.utia_encoding = parse_utia_encoding(parsed.get("encoding"));
  apply_table_read_options(parsed, options);
  const BrdfTable table = read_table_file(path, options);
  const TableSummary s = summarize_table(table);

  std::ostream& out = std::cout;
  const auto meta = [&table](const std::string& key) -> std::string {
    const auto it = table.metadata.find(key);
    return it == table.metadata.end() ? std::string() : it->second;
  };
  out << "file: " << path << "\n";
  out << "format: " << meta("source_format") << "\n";
  if (!meta("encoding").empty()) out << "encoding: " << meta("encoding") << "\n";
  out << "samples: " << s.sample_count << "\n";
  out << "observed: " << s.observed_count << "\n";
  out << "missing: " << s.missing_count << "\n";
  out << "missing fraction: " << number(s.missing_fraction) << "\n";
  out << "channels: " << s.channel_count << "\n";
  if (s.gridded) {
    out << "layout: grid " << s.grid_shape[0] << " x " << s.grid_shape[1] << " x "
        << s.grid_shape[2] << " x " << s.grid_shape[3] << " (theta_i x phi_i x theta_o x phi_o)\n";
  } else {
    out << "layout: scattered\n";
  }
  out << "isotropic: ";
  if (s.single_phi_i) {
    out << "yes (one phi_i)\n";
  } else if (options.isotropic) {
    out << "yes (declared with --isotropic)\n";
  } else if (s.isotropic) {
    out << "yes (" << (meta("source_format") == "merl" ? "MERL half/difference layout" : "flagged")
        << ")\n";
  } else {
    out << "no\n";
  }
  if (!meta("channel_mapping").empty()) out << "channel mapping: " << meta("channel_mapping") << "\n";
  if (!meta("columns_inferred").empty()) out << "columns inferred: " << meta("columns_inferred") << "\n";
  if (s.observed_count > 0) {
    out << "theta_i range (deg): " << degrees(s.theta_i) << "\n";
    out << "phi_i range (deg): " << degrees(s.phi_i) << "\n";
    out << "theta_o range (deg): " << degrees(s.theta_o) << "\n";
    out << "phi_o range (deg): " << degrees(s.phi_o) << "\n";
    const char* names[3] = {"R", "G", "B"};
    for (int c = 0; c < (s.channel_count == 1 ? 1 : 3); ++c) {
      out << "value " << (s.channel_count == 1 ? "" : names[c]) << (s.channel_count == 1 ? "" : " ")
          << "range: " << number(s.value_min[static_cast<std::size_t>(c)]) << " .. "
          << number(s.value_max[static_cast<std::size_t>(c)]) << "\n";
    }
  } else {
    out << "domain: no observed samples\n";
  }
  out << "negative values: " << s.negative_count << "\n";
  out << "nan values: " << s.nan_count << "\n";
  if (!meta("source_nan_count").empty())
    out << "nan values in source: " << meta("source_nan_count") << "\n";
  if (!meta("negative_count").empty())
    out << "negative values in source: " << meta("negative_count") << "\n";
  // The wavelength-column check the fit runs (table/channel_artifact.h): what it will leave out.
  const ChannelArtifact artifact = detect_channel_artifact(table);
  if (!artifact.samples.empty()) {
    out << "instrument artifact: " << artifact.samples.size() << " samples in " << artifact.runs.size()
        << " scan(s): one channel stays lobe-bright towards grazing while the others fall (not "
           "reflectance; `fit` leaves them out unless --instrument-artifacts keep), e.g. "
        << describe_longest_run(artifact) << "\n";
  }
  for (const auto& [key, value] : table.metadata) {
    if (key == "source_format" || key == "source_file" || key == "encoding" ||
        key == "source_nan_count" || key == "negative_count" || key == "channel_mapping" ||
        key == "columns_inferred") {
      continue;
    }
    out << "metadata " << key << ": " << value << "\n";
  }
  return kExitOk;
}

}  // namespace brdfmap::cli
