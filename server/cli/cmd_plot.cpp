// brdfmap plot FIT.json [TABLE]: distribution.png (d and f heat maps), slices.png (the
// paper's Fig. 6-7) and, with a table, compare.png (measured | reconstructed | difference
// renders under a light near the view direction and one far from it; Fig. 2 and 8).
#include <filesystem>
#include <iostream>
#include <optional>

#include "cli/args.h"
#include "cli/commands.h"
#include "cli/render_inputs.h"
#include "cli/table_read_options.h"
#include "image/distribution_plot_data.h"
#include "image/image_io.h"
#include "image/plots.h"
#include "model/fitted_brdf.h"
#include "render/distribution_view.h"
#include "render/sphere_renderer.h"
#include "table/table_interpolator.h"

namespace brdfmap::cli {
namespace {

const std::vector<OptionSpec> kPlotOptions = with_table_read_options({
    {"out", "DIR", "output directory, created if missing (default plots); -o is the same"},
    {"theta-bins", "N", "theta_h cells of the plot grid on [0, 90] degrees (default 45)"},
    {"phi-bins", "N", "phi_h cells of the plot grid on [0, 360) degrees (default 90)"},
    {"slice-phi", "DEG", "azimuth of a theta_h slice (default 0 and 90)", true},
    {"slice-theta", "DEG", "elevation of a phi_h slice (default 10 and 30)", true},
    {"scale", "NAME", "value axis of heat maps and slices: log (default) or linear"},
    {"decades", "D", "decades shown by the log scale (default 4)"},
    {"near-light", "THETA,PHI", "compare.png: the light near the view direction (default 10,0)"},
    {"far-light", "THETA,PHI", "compare.png: the light far from it (default 60,0)"},
    {"size", "PX", "compare.png: render size (default 192)"},
    {"exposure", "EV", "compare.png: exposure in stops (default 0)"},
    {"threads", "N", "compare.png: render threads, 0 = all cores (default 0)"},
    {"encoding", "NAME", "UTIA table value encoding: linear (default), srgb, utia_scaled"},
});

std::vector<double> degrees_list(const ParsedArgs& parsed, const std::string& option,
                                 const std::vector<double>& fallback) {
  std::vector<double> radians;
  for (const std::string& text : parsed.all(option)) {
    for (const double v : parse_number_list(text, option)) radians.push_back(degrees_to_radians(v));
  }
  if (radians.empty()) {
    for (const double v : fallback) radians.push_back(degrees_to_radians(v));
  }
  return radians;
}

}  // namespace

int cmd_plot(const Args& raw_args) {
  const ParsedArgs parsed = parse_args(expand_short_out(raw_args), kPlotOptions);
  if (parsed.help) {
    std::cout << format_help(
        "brdfmap plot FIT.json [TABLE] [-o DIR] [options]",
        "Writes DIR/distribution.png (observed d and fitted f over (theta_h, phi_h), shared "
        "colour scale), DIR/slices.png (d and f along theta_h and phi_h) and, when TABLE is "
        "given, DIR/compare.png (measured | reconstructed | difference sphere renders). "
        "Without TABLE only f is drawn. compare.png needs a gridded table.",
        kPlotOptions);
    return kExitOk;
  }
  if (parsed.positional.empty() || parsed.positional.size() > 2) {
    throw UsageError("expected FIT.json [TABLE], got " + std::to_string(parsed.positional.size()) +
                     " positional arguments (see --help)");
  }
  PlotStyle style;
  const std::string scale = parsed.get("scale", "log");
  if (scale != "log" && scale != "linear") {
    throw UsageError("option --scale expects 'log' or 'linear', got '" + scale + "'");
  }
  style.scale = scale == "log" ? PlotScale::logarithmic : PlotScale::linear;
  style.log_decades = parsed.get_double("decades", 4.0);
  style.validate();
  DistributionViewOptions view_options;
  view_options.theta_bins = parsed.get_int("theta-bins", 45);
  view_options.phi_bins = parsed.get_int("phi-bins", 90);
  view_options.validate();
  RenderOptions render_options;
  render_options.size = parsed.get_int("size", 192);
  render_options.threads = parsed.get_int("threads", 0);
  render_options.validate();
  PngOptions png;
  png.exposure_ev = parsed.get_double("exposure", 0.0);
  png.validate();
  const DirectionalLight near_light = parse_light(parsed.get("near-light", "10,0"), "near-light",
                                                  kDefaultLightSolidAngle);
  const DirectionalLight far_light = parse_light(parsed.get("far-light", "60,0"), "far-light",
                                                 kDefaultLightSolidAngle);
  ReadOptions read_options;
  if (parsed.has("encoding"))
    read_options.utia_encoding = parse_utia_encoding(parsed.get("encoding"));
  apply_table_read_options(parsed, read_options);

  const ModelSource model = read_model_source(parsed.positional[0], read_options);
  if (!model.fit) {
    throw UsageError("the first argument must be a fit.json (schema " + std::string(kFitSchema) +
                     "), got a table: " + parsed.positional[0]);
  }
  std::optional<BrdfTable> table;
  if (parsed.positional.size() == 2) table = read_table_file(parsed.positional[1], read_options);

  const FittedBrdf fitted(model.fit->parameters);
  const DistributionView view = distribution_view(fitted, table ? &*table : nullptr, view_options);
  const DistributionPlotData data = distribution_plot_data(
      view, std::filesystem::path(parsed.positional[0]).filename().string() +
                (table ? " vs " + std::filesystem::path(parsed.positional[1]).filename().string()
                       : std::string()) +
                (view.lobe == 1 ? "  (green lobe of a per-channel fit)" : ""));

  const std::filesystem::path dir = parsed.get("out", "plots");
  std::filesystem::create_directories(dir);
  write_bytes((dir / "distribution.png").string(), plot_distribution_png(data, style));
  const auto slices = distribution_slices(data, degrees_list(parsed, "slice-phi", {0.0, 90.0}),
                                          degrees_list(parsed, "slice-theta", {10.0, 30.0}));
  write_bytes((dir / "slices.png").string(), plot_lines_png(slices, style));
  std::cout << "wrote " << (dir / "distribution.png").string() << "\nwrote "
            << (dir / "slices.png").string() << "\n";
  if (!table) return kExitOk;

  std::optional<TableInterpolator> measured;
  try {
    measured.emplace(*table);
  } catch (const InvalidArgument& e) {
    std::cerr << "brdfmap plot: compare.png not written: " << e.what() << "\n";
    return kExitFailure;
  }
  std::vector<ComparisonRow> rows;
  const std::pair<const char*, DirectionalLight> configurations[] = {
      {"light near the view direction", near_light},
      {"light far from the view direction", far_light}};
  for (const auto& [name, light] : configurations) {
    const Spherical angles = spherical_from_direction(light.direction);
    const std::string label =
        std::string(name) + " (theta " +
        std::to_string(static_cast<int>(std::lround(radians_to_degrees(angles.theta)))) + ", phi " +
        std::to_string(static_cast<int>(std::lround(radians_to_degrees(angles.phi)))) + ")";
    rows.push_back({label, render_sphere(*measured, {light}, render_options),
                    render_sphere(fitted, {light}, render_options),
                    relative_rms_at_nodes(fitted, *table)});
  }
  write_bytes((dir / "compare.png").string(), comparison_sheet_png(rows, png, style));
  std::cout << "wrote " << (dir / "compare.png").string() << "\n";
  return kExitOk;
}

}  // namespace brdfmap::cli
