// brdfmap eval: evaluate a fit at the directions of a CSV file (degrees), write CSV to stdout.
#include <iostream>
#include <memory>

#include "cli/args.h"
#include "cli/commands.h"
#include "formats/direction_csv.h"
#include "formats/file_bytes.h"
#include "json/fit_json.h"
#include "math/errors.h"
#include "model/evaluate_directions.h"
#include "model/fitted_brdf.h"
#include "model/measured_response.h"

namespace brdfmap::cli {

int cmd_eval(const Args& args) {
  const std::vector<OptionSpec> specs = {
      {"as-measured", "", "the values the instrument would read: the fit's measured response (fit.json "
                          "measured_response) applied to the material; without it, the material itself"}};
  const ParsedArgs parsed = parse_args(args, specs);
  if (parsed.help) {
    std::cout << format_help("brdfmap eval FIT.json DIRECTIONS.csv",
                             "Evaluates the fitted BRDF at every row of DIRECTIONS.csv (header "
                             "theta_i,phi_i,theta_o,phi_o, degrees; '#' starts a comment) and "
                             "writes theta_i,phi_i,theta_o,phi_o,r,g,b to stdout.",
                             specs);
    return kExitOk;
  }
  if (parsed.positional.size() != 2) throw UsageError("expected FIT.json and DIRECTIONS.csv (see --help)");
  const FitResult fit = read_fit_file(parsed.positional[0]);
  const std::shared_ptr<const BrdfFunction> brdf =
      parsed.has("as-measured") ? as_measured(fit.parameters) : std::make_shared<FittedBrdf>(fit.parameters);
  const std::string& path = parsed.positional[1];
  const std::vector<DegreeDirections> directions = parse_direction_csv(read_file_bytes(path), path);
  std::cout << write_direction_values_csv(directions, evaluate_at_degrees(*brdf, directions));
  return kExitOk;
}

}  // namespace brdfmap::cli
