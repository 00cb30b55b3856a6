// brdfmap export: write a fit for a renderer (Mitsuba 3, pbrt-v4, MaterialX), as a MERL
// .binary table, as a directional-albedo table, as a BRDF Explorer shader, or as an RGL
// tensor file (.bsdf) of the fitted model.
#include <fstream>
#include <iostream>

#include "cli/args.h"
#include "cli/commands.h"
#include "export/fit_export.h"
#include "json/fit_json.h"
#include "math/errors.h"
#include "model/fitted_brdf.h"

namespace brdfmap::cli {

int cmd_export(const Args& args) {
  const std::vector<OptionSpec> specs = {
      {"to", "NAME", std::string("what to write: ") + export_target_names()},
      {"out", "OUT", "output file, also -o (default: FIT with the export's extension)"},
  };
  Args expanded;
  for (const std::string& arg : args) expanded.push_back(arg == "-o" ? "--out" : arg);
  const ParsedArgs parsed = parse_args(expanded, specs);
  if (parsed.help) {
    std::cout << format_help(
        "brdfmap export FIT.json --to mitsuba|pbrt|materialx|merl|albedo|brdf-explorer|rgl|rgl-spectral [-o OUT]",
        "mitsuba, pbrt and materialx write a GGX + Lambert stand-in (anisotropic where the fit is) fitted to the "
        "reconstruction (its relRMS is printed and written into the file); merl writes the "
        "reconstruction as a MERL .binary table (anisotropic fits as their azimuthal average); "
        "albedo writes E(theta_i) per channel as CSV with the white-furnace check; brdf-explorer "
        "writes a BRDF Explorer .brdf file whose GLSL evaluates the fitted model itself; rgl "
        "writes the fitted model as an RGL tensor file (.bsdf) for Mitsuba 3's measured plugin (RGB "
        "variants), rgl-spectral as a spectral one for pbrt-v4's measured material.",
        specs);
    return kExitOk;
  }
  if (parsed.positional.size() != 1) throw UsageError("expected one FIT.json (see --help)");
  if (!parsed.has("to")) throw UsageError(std::string("--to is required: one of ") + export_target_names());
  ExportTarget target;
  try {
    target = parse_export_target(parsed.get("to"));
  } catch (const InvalidArgument& e) {
    throw UsageError(e.what());
  }
  const std::string& fit_path = parsed.positional[0];
  const FitResult fit = read_fit_file(fit_path);
  const FittedBrdf brdf(fit.parameters);
  const ExportOutput output = export_fit(brdf, target, fit_path);
  std::string out_path = parsed.get("out");
  if (out_path.empty()) {
    const auto dot = fit_path.rfind('.');
    const auto slash = fit_path.rfind('/');
    const bool has_extension = dot != std::string::npos && (slash == std::string::npos || dot > slash);
    out_path = (has_extension ? fit_path.substr(0, dot) : fit_path) + output.extension;
  }
  std::ofstream out(out_path, std::ios::binary);
  out.write(output.bytes.data(), static_cast<std::streamsize>(output.bytes.size()));
  out.close();
  if (!out) throw std::runtime_error("cannot write '" + out_path + "'");
  for (const auto& note : output.notes) std::cout << note << "\n";
  std::cout << "wrote " << out_path << " (" << to_string(target) << ", " << output.bytes.size()
            << " bytes)\n";
  return kExitOk;
}

}  // namespace brdfmap::cli
