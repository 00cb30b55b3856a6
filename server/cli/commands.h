// The brdfmap subcommands. Each takes the arguments after its name and returns an ExitCode.
// Each lives in its own cmd_<name>.cpp file.
#pragma once

#include <string>
#include <vector>

namespace brdfmap::cli {

using Args = std::vector<std::string>;

int cmd_info(const Args& args);     ///< describe a table file
int cmd_convert(const Args& args);  ///< convert a table between formats
int cmd_synth(const Args& args);    ///< sample an analytic BRDF into a table
int cmd_fit(const Args& args);      ///< fit the model, write fit.json
int cmd_eval(const Args& args);     ///< evaluate a fit at directions from a CSV
int cmd_table(const Args& args);    ///< write a reconstructed table from a fit
int cmd_render(const Args& args);   ///< render a sphere preview
int cmd_plot(const Args& args);     ///< plot d and f
int cmd_export(const Args& args);   ///< write a fit for renderers (materials, MERL, albedo)

}  // namespace brdfmap::cli
