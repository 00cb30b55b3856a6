// bench_render: render time of the 512 x 512 sphere preview with 1 and 64 lights, on 1 and 2
// threads, with the fitted model's tabulated g against the reference that recomputes g by
// quadrature for every evaluation (issue 4's goal: >= 10x for 1 light), and the growth of render
// time with the number of lights and the image size.
//
// Usage: bench_render --fragments DIR --plots DIR [--quick]
// Writes DIR/render.md (Markdown section of bench/REPORT.md) and plots/render_scaling.png.
#include <cmath>
#include <cstdio>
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

double time_render(const BrdfFunction& brdf, int lights, int size, int threads, int repeats) {
  const std::vector<DirectionalLight> light_set = make_lights(lights);
  RenderOptions options;
  options.size = size;
  options.threads = threads;
  return time_repeated(repeats, [&] { render_sphere(brdf, light_set, options); }).median();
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

  MarkdownTable table_md({"lights", "threads", "fitted (tabulated g), s", "reference (quadrature g), s",
                          "speed-up"});
  double speedup_one_light = 0.0;
  for (int lights : {1, 64}) {
    for (int threads : {1, 2}) {
      const double t_fit = time_render(fitted, lights, 512, threads, repeats);
      std::string t_ref_text = "not run (see below)", ratio_text = "";
      // The reference evaluates two quadratures per light and pixel: only the 1-light case is
      // affordable inside the bench's time budget.
      if (lights == 1) {
        const double t_ref = time_render(reference, lights, 512, threads, reference_repeats);
        t_ref_text = format("%.3f", t_ref);
        ratio_text = format("%.1fx", t_ref / t_fit);
        if (threads == 1) speedup_one_light = t_ref / t_fit;
      }
      table_md.add_row({std::to_string(lights), std::to_string(threads), format("%.4f", t_fit),
                        t_ref_text, ratio_text});
    }
  }
  out += "512 x 512 sphere, medians of " + std::to_string(repeats) + " renders (reference: " +
         std::to_string(reference_repeats) + "); material: satin fitted at `standard`.\n\n";
  out += table_md.str() + "\n";
  out += format("Goal (issue 4): 1-light fitted render >= 10x faster than the quadrature "
                "reference: %.1fx, %s.\n\n",
                speedup_one_light, goal_word(speedup_one_light >= 10.0));
  out += "The reference's 64-light render is not run: it costs about 64 times its 1-light "
         "render.\n\n";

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
      const double t = time_render(fitted, lights, size, 1, cli.quick ? 1 : 3);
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
