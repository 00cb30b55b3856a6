// brdfmap table: write a reconstructed table from a fit (any regular sampling, or UTIA's).
#include <iostream>

#include "cli/args.h"
#include "cli/commands.h"
#include "json/fit_json.h"
#include "json/front_end_defaults.h"
#include "json/table_io.h"
#include "model/fitted_brdf.h"
#include "model/reconstruct_table.h"

namespace brdfmap::cli {

int cmd_table(const Args& args) {
  const std::vector<OptionSpec> specs = {
      {"format", "NAME", "output format: csv, json, utia (default: from OUT's extension)"},
      {"encoding", "NAME", "UTIA value encoding: linear (default), srgb, utia_scaled"},
      {"theta-step", "DEG", "theta step of the grid (default 15; utia: fixed 15)"},
      {"phi-step", "DEG", "phi step of the grid (default 15; utia: fixed 7.5)"},
      {"theta-max", "DEG", "largest theta, at most 90 (default 75; utia: fixed 75)"},
  };
  const ParsedArgs parsed = parse_args(args, specs);
  if (parsed.help) {
    std::cout << format_help("brdfmap table FIT.json OUT [--format csv|json|utia] "
                             "[--theta-step D --phi-step D --theta-max D]",
                             "Samples the fitted BRDF on a regular grid (the same for incidence "
                             "and view) and writes it as a table. theta = 90 is evaluated 1e-6 "
                             "rad above the horizon.",
                             specs);
    return kExitOk;
  }
  if (parsed.positional.size() != 2) throw UsageError("expected FIT.json and OUT (see --help)");
  std::optional<TableFormat> format;
  if (parsed.has("format")) format = parse_table_format(parsed.get("format"));
  if (!format) format = format_from_extension(parsed.positional[1]);
  if (!format) throw UsageError("cannot tell the output format from '" + parsed.positional[1] + "': use --format");
  const bool utia = *format == TableFormat::utia;
  if (utia && (parsed.has("theta-step") || parsed.has("phi-step") || parsed.has("theta-max"))) {
    throw UsageError("the UTIA layout is fixed (theta 0..75 step 15, phi step 7.5): drop the step options");
  }
  const double theta_step =
      parsed.get_double("theta-step", utia ? kUtiaThetaStepDeg : kDefaultTableThetaStepDeg);
  const double phi_step =
      parsed.get_double("phi-step", utia ? kUtiaPhiStepDeg : kDefaultTablePhiStepDeg);
  const double theta_max =
      parsed.get_double("theta-max", utia ? kUtiaThetaMaxDeg : kDefaultTableThetaMaxDeg);
  const RegularGrid grid = regular_grid(degrees_to_radians(theta_step), degrees_to_radians(theta_max),
                                        degrees_to_radians(phi_step));
  const FitResult fit = read_fit_file(parsed.positional[0]);
  const FittedBrdf brdf(fit.parameters);
  BrdfTable table = reconstruct_table(brdf, grid);
  table.metadata["source_file"] = parsed.positional[0];
  WriteOptions write;
  if (parsed.has("encoding")) write.utia_encoding = parse_utia_encoding(parsed.get("encoding"));
  write_table_file(table, parsed.positional[1], format, write);
  std::cout << "wrote " << parsed.positional[1] << " (" << table.size() << " samples, "
            << grid.theta_i.size() << " x " << grid.phi_i.size() << " directions)\n";
  return kExitOk;
}

}  // namespace brdfmap::cli
