// The table-reading options that info, convert, fit, render and plot share (header only):
// --channels (how value columns become R, G, B), --isotropic (declare the material
// isotropic) and --theta-max (drop an instrument's horizon taper). --format and --encoding stay with each command, whose help words them.
#pragma once

#include <vector>

#include "cli/args.h"
#include "formats/channel_mode.h"
#include "json/table_io.h"

namespace brdfmap::cli {

/// The option specs to append to a command's own.
inline std::vector<OptionSpec> table_read_option_specs() {
  return {
      {"channels", "MODE",
       "value columns: auto (default; wavelength-named ASTM columns such as 465nm are a "
       "spectrum mapped to linear sRGB, others 1 or 3 columns as they are), spectral (require "
       "wavelength columns), as-is (1 or 3 columns in file order as one channel or R, G, B)"},
      {"isotropic", "",
       "the material is isotropic (f depends on phi_o - phi_i only); tables with one phi_i are "
       "treated so without it"},
      {"theta-max", "DEG",
       "read samples with theta_i or theta_o above DEG as missing (goniometer software tapers "
       "its values to 0 near the horizon, e.g. a Mini-Diff above 75); default: such a taper is "
       "detected from the values and cut where it starts (said in the metadata and the fit's "
       "notes); 90 keeps every sample"},
  };
}

/// `specs` followed by table_read_option_specs().
inline std::vector<OptionSpec> with_table_read_options(std::vector<OptionSpec> specs) {
  for (OptionSpec& spec : table_read_option_specs()) specs.push_back(std::move(spec));
  return specs;
}

/// Copies --channels and --isotropic into `options` (InvalidArgument for a bad mode name).
inline void apply_table_read_options(const ParsedArgs& parsed, ReadOptions& options) {
  if (parsed.has("channels")) options.channels = parse_channel_mode(parsed.get("channels"));
  if (parsed.has("isotropic")) options.isotropic = true;
  if (parsed.has("theta-max")) options.theta_max_deg = parsed.get_double("theta-max", 90.0);
}

}  // namespace brdfmap::cli
