// bench_preview: wall time of the 512 x 512 sphere preview of a fitted model (issue 13's goals:
// 1 light <= 20 ms and a 64-light environment <= 0.3 s on 2 threads), with the pieces a preview
// request pays for timed apart: building the model, the render, the PNG encoding. The render is
// also timed against the straightforward per-pixel loop (sphere_surface_frame +
// shade_sphere_point, one BrdfFunction::evaluate per pixel and light) on the same image, so the
// speed-up of the renderer's own path is measured in the same run.
//
// Usage: bench_preview --fragments DIR --plots DIR [--quick]
// Writes DIR/preview.md (Markdown section of bench/REPORT.md).
#include <cmath>
#include <cstdio>
#include <functional>
#include <optional>
#include <utility>
#include <string>
#include <vector>

#include "common/bench_cli.h"
#include "common/bench_support.h"
#include "common/peak_rss.h"
#include "fit/fitter.h"
#include "image/image_io.h"
#include "model/fitted_brdf.h"
#include "render/environment_lights.h"
#include "render/sphere_renderer.h"
#include "suite/material_suite.h"
#include "table/table_interpolator.h"

using namespace brdfmap;
using namespace brdfmap::bench;

namespace {

constexpr int kSize = 512;

/// A synthetic sky: a bright sun above and to the right of the camera, a blue gradient above
/// the horizon and a dim ground below, as an HDR lat-long map would have.
LatLongImage synthetic_sky(int width, int height) {
  LatLongImage map;
  map.width = width;
  map.height = height;
  map.rgb.resize(3 * static_cast<std::size_t>(width) * height);
  const Vec3 sun = Vec3{0.5, 0.6, 0.62}.normalized();
  for (int r = 0; r < height; ++r) {
    for (int c = 0; c < width; ++c) {
      const Vec3 d = latlong_direction((c + 0.5) / width, (r + 0.5) / height);
      const double sun_glow = std::exp(-(1.0 - d.dot(sun)) * 400.0) * 200.0;
      const double sky = d.y > 0.0 ? 0.4 + 0.6 * d.y : 0.08;
      float* p = &map.rgb[3 * (static_cast<std::size_t>(r) * width + c)];
      p[0] = static_cast<float>(sun_glow + sky * 0.55);
      p[1] = static_cast<float>(sun_glow + sky * 0.7);
      p[2] = static_cast<float>(sun_glow * 0.9 + sky * 1.0);
    }
  }
  return map;
}

/// The straightforward renderer: every pixel through the public single-point rule.
RenderImage render_per_pixel(const BrdfFunction& brdf, const std::vector<DirectionalLight>& lights,
                             int size) {
  RenderImage image;
  image.size = size;
  const std::size_t pixels = static_cast<std::size_t>(size) * size;
  image.rgb.assign(3 * pixels, 0.0f);
  image.on_sphere.assign(pixels, 0);
  image.hole.assign(pixels, 0);
  for (int row = 0; row < size; ++row) {
    for (int column = 0; column < size; ++column) {
      const auto frame =
          sphere_surface_frame(pixel_center_x(column, size), pixel_center_y(row, size), 0.0);
      if (!frame) continue;
      const std::size_t i = image.index(row, column);
      image.on_sphere[i] = 1;
      const auto value = shade_sphere_point(brdf, lights, *frame);
      if (!value) {
        image.hole[i] = 1;
        continue;
      }
      for (int c = 0; c < 3; ++c) image.rgb[3 * i + c] = static_cast<float>((*value)[c]);
    }
  }
  return image;
}

std::string ms(double seconds) { return format("%.1f", 1e3 * seconds); }

}  // namespace

int main(int argc, char** argv) {
  const BenchCli cli = parse_bench_cli(argc, argv);
  std::string out = "## Preview speed\n\n";
  const std::vector<SuiteMaterial> materials = suite_materials();
  const BrdfTable table = sample_case(*materials[1].truth, SynthGrid::utia(), false, 7);
  const FitResult fit = fit_brdf(table, FitOptions{});
  if (fit.diagnostics.status == FitStatus::failed) {
    out += "Not measured: fitting the satin material failed (" + fit.diagnostics.reason + ").\n\n";
    write_text_file(cli.fragments + "/preview.md", out);
    std::printf("%s", out.c_str());
    return 0;
  }
  const int fast_repeats = cli.quick ? 3 : 21;
  const int slow_repeats = cli.quick ? 1 : 7;

  const Timing build = time_repeated(slow_repeats, [&] { FittedBrdf built(fit.parameters); });
  const FittedBrdf brdf(fit.parameters);

  struct Scene {
    std::string name;
    std::vector<DirectionalLight> lights;
  };
  const LatLongImage sky = synthetic_sky(256, 128);
  std::vector<Scene> scenes;
  scenes.push_back({"1 light", {directional_light_from_degrees(30.0, 45.0)}});
  scenes.push_back({"64-light environment", reduce_environment_median_cut(sky, 64)});

  MarkdownTable md({"scene", "lights", "threads", "render min, ms", "render median, ms",
                    "per-pixel loop median, ms", "speed-up"});
  std::vector<double> goal_median(scenes.size(), 0.0);
  RenderImage one_light_image;
  for (std::size_t s = 0; s < scenes.size(); ++s) {
    const Scene& scene = scenes[s];
    const int repeats = s == 0 ? fast_repeats : slow_repeats;
    const Timing loop =
        time_repeated(s == 0 ? slow_repeats : 1, [&] { render_per_pixel(brdf, scene.lights, kSize); });
    for (int threads : {1, 2}) {
      RenderOptions options;
      options.size = kSize;
      options.threads = threads;
      RenderImage image;
      const Timing t = time_repeated(repeats, [&] { image = render_sphere(brdf, scene.lights, options); });
      if (threads == 2) goal_median[s] = t.median();
      if (s == 0) one_light_image = image;
      md.add_row({scene.name, std::to_string(scene.lights.size()), std::to_string(threads),
                  ms(t.minimum()), ms(t.median()), threads == 1 ? ms(loop.median()) : "",
                  threads == 1 ? format("%.1fx", loop.median() / t.median()) : ""});
    }
  }
  // The measured-table preview (the service's source=measured): the same sphere and light, the
  // table interpolated where the fit would be evaluated.
  const TableInterpolator measured(table);
  double measured_goal_median = 0.0;
  MarkdownTable measured_md({"threads", "render min, ms", "render median, ms", "hole pixels"});
  for (int threads : {1, 2}) {
    RenderOptions options;
    options.size = kSize;
    options.threads = threads;
    RenderImage image;
    const Timing t =
        time_repeated(fast_repeats, [&] { image = render_sphere(measured, scenes[0].lights, options); });
    if (threads == 2) measured_goal_median = t.median();
    measured_md.add_row({std::to_string(threads), ms(t.minimum()), ms(t.median()),
                         std::to_string(image.hole_pixels)});
  }
  const Timing png = time_repeated(fast_repeats, [&] { encode_png(one_light_image, {}, 1); });
  const Timing png2 = time_repeated(fast_repeats, [&] { encode_png(one_light_image, {}, 2); });
  const std::size_t png_bytes = encode_png(one_light_image).size();
  // The service's path: a one-thread render, and its PNG either after it or beside it
  // (render_sphere_png, one encoder thread), as render_preview runs it.
  RenderOptions service_options;
  service_options.size = kSize;
  service_options.threads = 1;
  const Timing after = time_repeated(fast_repeats, [&] {
    encode_png(render_sphere(brdf, scenes[0].lights, service_options), {}, 1);
  });
  const Timing beside = time_repeated(fast_repeats, [&] {
    render_sphere_png(brdf, scenes[0].lights, service_options, {}, 1);
  });

  out += format("512 x 512 sphere (%zu covered pixels), satin fitted at `standard` on the UTIA "
                "grid; %d repeats per 1-light timing, %d per environment timing (the per-pixel "
                "loop: %d and 1), 1 and 2 threads. The environment is a synthetic sky (sun, "
                "gradient, ground; 256 x 128 lat-long) reduced to 64 lights by median cut. "
                "\"per-pixel loop\" is the straightforward renderer (one "
                "`BrdfFunction::evaluate` per pixel and light through `shade_sphere_point`, "
                "1 thread).\n\n",
                one_light_image.covered_pixels, fast_repeats, slow_repeats, slow_repeats);
  out += md.str() + "\n";
  out += format("Other parts of a preview request: building the FittedBrdf (densities and "
                "shadowing tables) min %s ms, median %s ms (the service caches the model, the "
                "CLI builds it once per command); PNG encoding of the 1-light image (%zu bytes, "
                "display codes, filter, deflate) on 1 thread min %s ms, median %s ms, on 2 "
                "threads min %s ms, median %s ms. The service's path (1 render thread): render "
                "then PNG min %s ms, median %s ms; PNG encoded beside the render "
                "(`render_sphere_png`, 1 encoder thread) min %s ms, median %s ms.\n\n",
                ms(build.minimum()).c_str(), ms(build.median()).c_str(), png_bytes,
                ms(png.minimum()).c_str(), ms(png.median()).c_str(), ms(png2.minimum()).c_str(),
                ms(png2.median()).c_str(), ms(after.minimum()).c_str(), ms(after.median()).c_str(),
                ms(beside.minimum()).c_str(), ms(beside.median()).c_str());
  out += "The measured-table preview (the satin table itself, interpolated; 1 light, " +
         std::to_string(fast_repeats) + " repeats):\n\n" + measured_md.str() + "\n";
  // Peak RSS per request kind, each in a child process of its own (common/peak_rss.h).
  {
    MarkdownTable rss({"work (one run in a fresh child)", "child start, MiB", "peak, MiB",
                       "increase, MiB"});
    RenderOptions options;
    options.size = kSize;
    options.threads = 2;
    const std::vector<std::pair<std::string, std::function<void()>>> kinds = {
        {"standard fit of the UTIA satin table", [&] { fit_brdf(table, FitOptions{}); }},
        {"1-light preview: build model, render, PNG",
         [&] {
           const FittedBrdf model(fit.parameters);
           encode_png(render_sphere(model, scenes[0].lights, options));
         }},
        {"64-light preview: build model, render, PNG",
         [&] {
           const FittedBrdf model(fit.parameters);
           encode_png(render_sphere(model, scenes[1].lights, options));
         }},
        {"measured-table preview: interpolator, render, PNG",
         [&] {
           const TableInterpolator interpolator(table);
           encode_png(render_sphere(interpolator, scenes[0].lights, options));
         }},
    };
    for (const auto& [name, work] : kinds) {
      const std::optional<PeakRss> r = peak_rss_in_child(work);
      if (!r) {
        rss.add_row({name, "not measured", "", ""});
        continue;
      }
      rss.add_row({name, format("%.1f", r->start_mib), format("%.1f", r->peak_mib),
                   format("%.1f", r->increase_mib())});
    }
    out += "Peak resident memory (issue 13), getrusage(RUSAGE_SELF).ru_maxrss of a forked child "
           "that does the work once; \"child start\" is what it shares with this bench at the "
           "fork, the increase is the work's own:\n\n" + rss.str() + "\n";
  }
  out += format("Goal (issue 13): 512 x 512 measured-table preview, 1 light, 2 threads <= 50 ms: "
                "%s ms, %s.\n\n",
                ms(measured_goal_median).c_str(), goal_word(measured_goal_median <= 0.050));
  out += format("Goal (issue 13): 512 x 512 preview, 1 light, 2 threads <= 20 ms: %s ms, %s.\n\n",
                ms(goal_median[0]).c_str(), goal_word(goal_median[0] <= 0.020));
  out += format("Goal (issue 13): 512 x 512 preview, 64-light environment, 2 threads <= 0.3 s: "
                "%.3f s, %s.\n\n",
                goal_median[1], goal_word(goal_median[1] <= 0.3));
  write_text_file(cli.fragments + "/preview.md", out);
  std::printf("%s", out.c_str());
  return 0;
}
