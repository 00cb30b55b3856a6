// brdfmap render (FIT.json | TABLE): an orthographic sphere preview (docs/method.md section 3).
// A fit renders through FittedBrdf (eq. 23 with the cosine restored), a table through the
// multilinear interpolator (eq. 22), with holes where the table has no data.
#include <chrono>
#include <filesystem>
#include <iostream>
#include <memory>

#include "cli/args.h"
#include "cli/commands.h"
#include "cli/render_inputs.h"
#include "cli/table_read_options.h"
#include "image/image_io.h"
#include "math/errors.h"
#include "model/fitted_brdf.h"
#include "render/environment_lights.h"
#include "render/sphere_renderer.h"
#include "table/table_interpolator.h"

namespace brdfmap::cli {
namespace {

const std::vector<OptionSpec> kRenderOptions = with_table_read_options({
    {"light", "THETA,PHI[,R,G,B[,OMEGA]]",
     "directional light: scene angles in degrees (theta from the view axis, phi from +x "
     "towards +y), radiance (default pi,pi,pi: a white Lambertian lit head-on shows 1) and "
     "solid angle; default: one light at 0,0",
     true},
    {"light-solid-angle", "SR", "solid angle of every --light without OMEGA (default 1)"},
    {"env", "FILE", "lat-long environment map (EXR, HDR) reduced to directional lights"},
    {"env-lights", "K", "number of lights the environment map is reduced to (default 64)"},
    {"size", "PX", "image width and height (default 256)"},
    {"tangent-angle", "DEG", "rotation of the tangent field about the normal (default 0)"},
    {"exposure", "EV", "PNG exposure in stops (default 0)"},
    {"threads", "N", "render and PNG encoding threads, 0 = all cores (default 0)"},
    {"shadowing", "MODE", "FIT: g(k) from the 'table' (default) or by 'direct' quadrature"},
    {"clamp-theta", "", "TABLE: clamp theta to the measured range instead of leaving holes"},
    {"measured-interp", "RULE",
     "TABLE: missing grid corners: strict (default; a hole wherever a weighted corner is "
     "missing), renormalize (blend the corners that exist), nearest (the heaviest corner that "
     "exists)"},
    {"incidence-interp", "RULE",
     "TABLE: between measured incidences: linear (default; in theta_i like every axis) or mirror "
     "(each bracketing incidence read at the same offset from its mirror direction, blended "
     "geometrically: a highlight between a goniometer's few incidences stays one highlight)"},
    {"encoding", "NAME", "UTIA table value encoding: linear (default), srgb, utia_scaled"},
    {"out", "FILE", "output image, .png or .exr (default render.png); -o is the same"},
});

}  // namespace

int cmd_render(const Args& raw_args) {
  const ParsedArgs parsed = parse_args(expand_short_out(raw_args), kRenderOptions);
  if (parsed.help) {
    std::cout << format_help(
        "brdfmap render (FIT.json | TABLE) [--light THETA,PHI[,R,G,B]]... [--env FILE "
        "[--env-lights K]] [--size PX] [--tangent-angle DEG] [--exposure EV] [--threads N] "
        "[-o OUT.png|OUT.exr]",
        "Renders a unit sphere seen orthographically along -z under directional lights. A "
        "fit.json renders the fitted model; a gridded table renders by multilinear "
        "interpolation, and pixels where it has no data are holes (PNG: magenta/black "
        "checkerboard; EXR: channel 'hole'). A table with one phi_i is rotated onto its plane "
        "of incidence (isotropic by construction); --measured-interp fills holes left by "
        "missing grid corners.",
        kRenderOptions);
    return kExitOk;
  }
  if (parsed.positional.size() != 1) {
    throw UsageError("expected one FIT.json or TABLE argument, got " +
                     std::to_string(parsed.positional.size()) + " (see --help)");
  }
  const std::string out_path = parsed.get("out", "render.png");
  const std::string extension = std::filesystem::path(out_path).extension().string();
  if (extension != ".png" && extension != ".exr" && extension != ".PNG" && extension != ".EXR") {
    throw UsageError("output '" + out_path + "' must end in .png or .exr");
  }
  RenderOptions options;
  options.size = parsed.get_int("size", 256);
  options.tangent_angle = degrees_to_radians(parsed.get_double("tangent-angle", 0.0));
  options.threads = parsed.get_int("threads", 0);
  options.validate();
  PngOptions png;
  png.exposure_ev = parsed.get_double("exposure", 0.0);
  png.validate();
  const std::string shadowing = parsed.get("shadowing", "table");
  if (shadowing != "table" && shadowing != "direct") {
    throw UsageError("option --shadowing expects 'table' or 'direct', got '" + shadowing + "'");
  }

  const double solid_angle = parsed.get_double("light-solid-angle", kDefaultLightSolidAngle);
  std::vector<DirectionalLight> lights;
  for (const std::string& spec : parsed.all("light")) {
    lights.push_back(parse_light(spec, "light", solid_angle));
  }
  if (parsed.has("env-lights") && !parsed.has("env")) {
    throw UsageError("option --env-lights needs --env FILE");
  }
  if (parsed.has("env")) {
    const LatLongImage map = read_environment_map(parsed.get("env"));
    const auto env_lights = reduce_environment_median_cut(map, parsed.get_int("env-lights", 64));
    lights.insert(lights.end(), env_lights.begin(), env_lights.end());
  }
  if (lights.empty() && !parsed.has("env")) {
    lights.push_back(parse_light("0,0", "light", solid_angle));
  }

  ReadOptions read_options;
  if (parsed.has("encoding"))
    read_options.utia_encoding = parse_utia_encoding(parsed.get("encoding"));
  apply_table_read_options(parsed, read_options);
  const ModelSource source = read_model_source(parsed.positional[0], read_options);
  std::unique_ptr<BrdfFunction> brdf;
  if (source.fit) {
    if (parsed.has("clamp-theta")) throw UsageError("--clamp-theta applies to a TABLE only");
    if (parsed.has("measured-interp")) {
      throw UsageError("--measured-interp applies to a TABLE only");
    }
    if (parsed.has("incidence-interp")) {
      throw UsageError("--incidence-interp applies to a TABLE only");
    }
    brdf = std::make_unique<FittedBrdf>(source.fit->parameters, shadowing == "direct"
                                                                    ? ShadowingEvaluation::direct
                                                                    : ShadowingEvaluation::table);
  } else {
    if (parsed.has("shadowing")) throw UsageError("--shadowing applies to a FIT.json only");
    InterpolatorOptions interpolator;
    interpolator.clamp_theta_to_edge = parsed.has("clamp-theta");
    if (parsed.has("measured-interp")) {
      interpolator.corners = parse_corner_rule(parsed.get("measured-interp"));
    }
    if (parsed.has("incidence-interp")) {
      interpolator.incidence = parse_incidence_rule(parsed.get("incidence-interp"));
    }
    if (!source.table->grid) {
      // A goniometer's scattered samples (e.g. a Cornell ASTM file) have no grid to interpolate.
      throw brdfmap::InvalidArgument(
          "TABLE is scattered (" + std::to_string(source.table->samples.size()) +
          " samples, no regular grid of directions): a measured preview interpolates a grid; fit it "
          "(brdfmap fit TABLE -o fit.json) and render the fit");
    }
    brdf = std::make_unique<TableInterpolator>(*source.table, interpolator);
  }

  const auto start = std::chrono::steady_clock::now();
  const RenderImage image = render_sphere(*brdf, lights, options);
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  const std::filesystem::path parent = std::filesystem::path(out_path).parent_path();
  if (!parent.empty()) std::filesystem::create_directories(parent);
  // The PNG encoder uses the render's threads too (--threads; 0 = all cores).
  write_render(out_path, image, png, options.threads);
  std::cout << "wrote " << out_path << " (" << image.size << "x" << image.size << ", "
            << lights.size() << " lights, " << image.hole_pixels << " hole pixels of "
            << image.covered_pixels << " on the sphere, " << seconds << " s)\n";
  return kExitOk;
}

}  // namespace brdfmap::cli
