// bench_render: render time of the 512 x 512 sphere preview with 1 and 64 lights, on 1 and 2
// threads, with the fitted model's tabulated g against the reference that recomputes g by
// quadrature for every evaluation (issue 4's goal: >= 10x for 1 light), and the growth of render
// time with the number of lights and the image size.
//
// Usage: bench_render --fragments DIR --plots DIR [--quick]
// Writes DIR/render.md (Markdown section of bench/REPORT.md) and plots/render_scaling.png.
#include <cmath>
#include <cstdio>
#include <map>
#include <tuple>
#include <string>
#include <vector>

#include "common/bench_support.h"
#include "common/bench_cli.h"
#include "fit/fitter.h"
#include "model/fitted_brdf.h"
#include "plot/scatter_plot.h"
#include "render/sphere_renderer.h"
#include "suite/material_suite.h"

using namespace brdfmap;
using namespace brdfmap::bench;

namespace {

/// n lights spread over the camera-facing hemisphere (Fibonacci spiral), total power 1.
std::vector<DirectionalLight> make_lights(int n) {
  if (n == 1) return {directional_light_from_degrees(30.0, 45.0)};
  std::vector<DirectionalLight> lights;
  const double golden = kPi * (3.0 - std::sqrt(5.0));
  for (int i = 0; i < n; ++i) {
    const double z = 1.0 - (i + 0.5) / n;  // cos(theta) uniform on the front hemisphere
    const double r = std::sqrt(1.0 - z * z);
    DirectionalLight light;
    light.direction = Vec3{r * std::cos(golden * i), r * std::sin(golden * i), z};
    light.radiance = {1.0 / n, 1.0 / n, 1.0 / n};
    lights.push_back(light);
  }
  return lights;
}

/// Median render time; a render slower than 2 s is not repeated (time budget).
/// Results are memoised per (brdf, lights, size, threads) so the scaling table reuses them.
double time_render(const BrdfFunction& brdf, int lights, int size, int threads, int repeats) {
  static std::map<std::tuple<const BrdfFunction*, int, int, int>, double> memo;
  const auto key = std::make_tuple(&brdf, lights, size, threads);
  if (auto it = memo.find(key); it != memo.end()) return it->second;
  const std::vector<DirectionalLight> light_set = make_lights(lights);
  RenderOptions options;
  options.size = size;
  options.threads = threads;
  std::vector<double> times;
  for (int r = 0; r < std::max(1, repeats); ++r) {
    const double t0 = now_seconds();
    render_sphere(brdf, light_set, options);
    times.push_back(now_seconds() - t0);
    if (times.back() > 2.0) break;
  }
  return memo[key] = median_of(times);
}

}  // namespace

int main(int argc, char** argv) {
  const BenchCli cli = parse_bench_cli(argc, argv);
  std::string out = "## Renders\n\n";
  // The satin material of the suite, fitted at the standard preset; its parameters drive both
  // evaluations, so only the way g is obtained differs.
  const std::vector<SuiteMaterial> materials = suite_materials();
  const BrdfTable table = sample_case(*materials[1].truth, SynthGrid::utia(), false, 7);
  FitOptions fit_options;
  const FitResult fit = fit_brdf(table, fit_options);
  if (fit.diagnostics.status == FitStatus::failed) {
    out += "Not measured: fitting the satin material failed (" + fit.diagnostics.reason +
           "), so there is no fitted model to render.\n\n";
    write_text_file(cli.fragments + "/render.md", out);
    std::printf("%s", out.c_str());
    return 0;
  }
  const FittedBrdf fitted(fit.parameters, ShadowingEvaluation::table);
  const FittedBrdf reference(fit.parameters, ShadowingEvaluation::direct);
  const int repeats = cli.quick ? 1 : 5;
  const int reference_repeats = cli.quick ? 1 : 3;

  MarkdownTable table_md({"lights", "threads", "512 x 512 fitted (tabulated g), s"});
  for (int lights : {1, 64}) {
    for (int threads : {1, 2}) {
      const double t_fit = time_render(fitted, lights, 512, threads, repeats);
      table_md.add_row({std::to_string(lights), std::to_string(threads), format("%.4f", t_fit)});
    }
  }
  out += "512 x 512 sphere, medians of " + std::to_string(repeats) +
         " renders (a single one when a render takes over 2 s); material: satin fitted at `standard`; "
         "64 lights spread over the camera-facing hemisphere.\n\n";
  out += table_md.str() + "\n";
  // The reference recomputes g(k1) and g(k2) by quadrature at every evaluation; at 512 x 512
  // that is minutes per frame, so both evaluations are timed on the same smaller image (the
  // cost of both is proportional to the number of shaded pixels, so the ratio carries over).
  const int reference_size = cli.quick ? 32 : 48;
  MarkdownTable ref_md({"image", "threads", "fitted s", "reference s", "speed-up",
                        "reference extrapolated to 512 x 512, s"});
  double speedup_one_light = 0.0;
  for (int threads : {1, 2}) {
    const double t_fit = time_render(fitted, 1, reference_size, threads, repeats);
    const double t_ref =
        time_render(reference, 1, reference_size, threads, threads == 1 ? reference_repeats : 1);
    if (threads == 1) speedup_one_light = t_ref / t_fit;
    const double scale = (512.0 * 512.0) / (reference_size * reference_size);
    ref_md.add_row({format("%d x %d, 1 light", reference_size, reference_size),
                    std::to_string(threads), format("%.5f", t_fit), format("%.4f", t_ref),
                    format("%.0fx", t_ref / t_fit), format("%.0f", t_ref * scale)});
  }
  out += "Tabulated g against the reference that integrates g by quadrature on every call "
         "(`ShadowingEvaluation::direct`), same fitted parameters, 1 light, medians of " +
         std::to_string(reference_repeats) + " renders (reference on 2 threads: 1 render):\n\n" + ref_md.str() + "\n";
  out += format("Goal (issue 4): 1-light fitted render >= 10x faster than the quadrature "
                "reference: %.0fx, %s.\n\n",
                speedup_one_light, goal_word(speedup_one_light >= 10.0));

  // Scaling with lights and image size (fitted evaluation, 1 thread).
  PlotSpec plot;
  plot.title = "Render time, fitted model, 1 thread";
  plot.x_label = "number of lights";
  plot.y_label = "seconds";
  MarkdownTable scaling({"size", "lights", "seconds"});
  std::vector<double> size_x, size_t_one;
  int colour = 0;
  for (int size : {128, 256, 512}) {
    PlotSeries series;
    series.name = format("%d x %d", size, size);
    series.colour = palette_colour(colour++);
    series.line = true;
    for (int lights : {1, 4, 16, 64}) {
      const double t = time_render(fitted, lights, size, 1, repeats);
      series.x.push_back(lights);
      series.y.push_back(t);
      scaling.add_row({std::to_string(size), std::to_string(lights), format("%.4f", t)});
      if (lights == 1) {
        size_x.push_back(static_cast<double>(size) * size);
        size_t_one.push_back(t);
      }
    }
    const double exponent = growth_exponent(series.x, series.y);
    out += format("- %d x %d: time ~ lights^%.2f\n", size, size, exponent);
    plot.series.push_back(series);
  }
  out += format("- 1 light: time ~ pixels^%.2f\n\n", growth_exponent(size_x, size_t_one));
  out += scaling.str() + "\n![render scaling](plots/render_scaling.png)\n\n";
  write_plot_png(cli.plots + "/render_scaling.png", plot);
  write_text_file(cli.fragments + "/render.md", out);
  std::printf("%s", out.c_str());
  return 0;
}
