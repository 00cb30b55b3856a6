// Measured (eq. 22) against reconstructed (eq. 23) renders of a UTIA-like table with nothing
// above 75 degrees: the measured render has holes exactly where a lit light or the view is
// above 75 degrees in the local frame; renders of complete models have none.
#include <catch2/catch.hpp>
#include <cmath>

#include "fit/fitter.h"
#include "model/fitted_brdf.h"
#include "render/sphere_renderer.h"
#include "synth/analytic_brdfs.h"
#include "synth/sample_table.h"
#include "table/table_grid.h"
#include "table/table_interpolator.h"

using namespace brdfmap;

namespace {

/// The hole rule of sphere_renderer.h for one light, written out from the pixel geometry.
bool expected_hole(const RenderImage& image, int row, int column, const DirectionalLight& light,
                   double cutoff) {
  const double x = pixel_center_x(column, image.size), y = pixel_center_y(row, image.size);
  const Vec3 n{x, y, std::sqrt(std::max(0.0, 1.0 - x * x - y * y))};
  const double cos_light = n.dot(light.direction);
  if (!(cos_light > 0.0) || !(n.z > 0.0)) return false;  // unlit or at the limb: no evaluation
  return n.z < std::cos(cutoff) || cos_light < std::cos(cutoff);
}

void require_holes_match(const RenderImage& image, const DirectionalLight& light, double cutoff) {
  std::size_t holes = 0;
  for (int r = 0; r < image.size; ++r) {
    for (int c = 0; c < image.size; ++c) {
      const std::size_t i = image.index(r, c);
      const bool expected = image.on_sphere[i] && expected_hole(image, r, c, light, cutoff);
      REQUIRE(static_cast<bool>(image.hole[i]) == expected);
      holes += expected;
    }
  }
  REQUIRE(holes > 0);
  REQUIRE(image.hole_pixels == holes);
}

WardParameters material() {
  WardParameters parameters;
  parameters.alpha_x = 0.25;
  parameters.alpha_y = 0.12;
  parameters.rho_s = {0.3, 0.25, 0.2};
  parameters.rho_d = {0.1, 0.12, 0.15};
  return parameters;
}

}  // namespace

TEST_CASE("Measured render of a UTIA-like table has holes exactly beyond 75 degrees") {
  const AnisotropicWard truth(material());
  const double cutoff = degrees_to_radians(75.0);
  // Two ways to miss the data: the UTIA grid ends at 75 degrees, or a grid that reaches 90
  // degrees has every sample above 75 degrees marked missing.
  MissingMask mask;
  mask.theta_cutoff_deg = 75.0;
  const BrdfTable utia = sample_table(truth, SynthGrid::utia());
  const BrdfTable masked = sample_table(truth, SynthGrid::regular(15.0, 90.0, 7.5), mask);
  REQUIRE(masked.missing_count() > 0);
  RenderOptions options;
  options.size = 72;
  options.threads = 2;
  for (const BrdfTable* table : {&utia, &masked}) {
    const TableInterpolator measured(*table);
    for (const double light_theta : {10.0, 60.0}) {
      const DirectionalLight light = directional_light_from_degrees(light_theta, 30.0);
      const RenderImage image = render_sphere(measured, {light}, options);
      require_holes_match(image, light, cutoff);
      REQUIRE(render_sphere(truth, {light}, options).hole_pixels == 0);
    }
  }
}

TEST_CASE("Reconstructed render of a fit to the holey table has no holes") {
  const AnisotropicWard truth(material());
  const BrdfTable table = sample_table(truth, SynthGrid::utia());
  FitOptions fit_options;
  fit_options.quality = Quality::draft;
  const FitResult fit = fit_brdf(table, fit_options);
  REQUIRE(fit.diagnostics.status != FitStatus::failed);
  const FittedBrdf reconstructed(fit.parameters);
  const TableInterpolator measured(table);
  RenderOptions options;
  options.size = 48;
  for (const double light_theta : {10.0, 60.0}) {
    const DirectionalLight light = directional_light_from_degrees(light_theta, 0.0);
    const RenderImage fitted_image = render_sphere(reconstructed, {light}, options);
    const RenderImage measured_image = render_sphere(measured, {light}, options);
    REQUIRE(fitted_image.hole_pixels == 0);
    REQUIRE(measured_image.hole_pixels > 0);
    // Every pixel the sphere covers has a finite, non-negative value.
    for (std::size_t i = 0; i < fitted_image.rgb.size(); ++i) {
      REQUIRE(std::isfinite(fitted_image.rgb[i]));
      REQUIRE(fitted_image.rgb[i] >= 0.0f);
    }
  }
}

TEST_CASE("A table with 10% dropout previews without holes under renormalize and nearest") {
  const AnisotropicWard truth(material());
  MissingMask mask;
  mask.dropout_fraction = 0.1;
  const BrdfTable table = sample_table(truth, SynthGrid::regular(15.0, 90.0, 15.0), mask, {}, 3);
  RenderOptions options;
  options.size = 64;
  options.threads = 2;
  const DirectionalLight light = directional_light_from_degrees(20.0, 30.0);
  const RenderImage strict = render_sphere(TableInterpolator(table), {light}, options);
  INFO("strict: " << strict.hole_pixels << " holes of " << strict.covered_pixels);
  // Most cells have at least one of their 16 corners missing.
  CHECK(strict.hole_pixels > strict.covered_pixels / 2);
  for (const CornerRule rule : {CornerRule::renormalize, CornerRule::nearest}) {
    InterpolatorOptions lenient;
    lenient.corners = rule;
    const RenderImage image = render_sphere(TableInterpolator(table, lenient), {light}, options);
    INFO(to_string(rule) << ": " << image.hole_pixels << " holes");
    CHECK(image.hole_pixels == 0);
    CHECK(image.covered_pixels == strict.covered_pixels);
  }
}

TEST_CASE("A goniometer table (one phi_i) previews like the isotropic material it samples") {
  GgxParameters p;
  p.alpha_x = p.alpha_y = 0.25;
  p.rho_d = {0.1, 0.1, 0.1};
  p.r0 = {0.5, 0.5, 0.5};
  const AnisotropicGgx truth(p);
  BrdfTable table = sample_table(
      truth, SynthGrid::instrument({0, 10, 20, 30, 40, 50, 60, 70, 80, 90}, {180}, 2.0, 5.0));
  REQUIRE(grid_if_regular(table));
  REQUIRE(table.grid->phi_i.size() == 1);
  const TableInterpolator measured(table);
  RenderOptions options;
  options.size = 48;
  options.threads = 2;
  const DirectionalLight light = directional_light_from_degrees(30.0, 0.0);
  const RenderImage image = render_sphere(measured, {light}, options);
  const RenderImage reference = render_sphere(truth, {light}, options);
  // Compare the brightest pixel (the highlight) and the mean over the pixels both cover.
  double peak = 0.0, peak_reference = 0.0, sum = 0.0, sum_reference = 0.0;
  for (std::size_t i = 0; i < image.on_sphere.size(); ++i) {
    if (!image.on_sphere[i] || image.hole[i]) continue;
    const double g = image.rgb[3 * i + 1], g_reference = reference.rgb[3 * i + 1];
    peak = std::max(peak, g);
    peak_reference = std::max(peak_reference, g_reference);
    sum += g;
    sum_reference += g_reference;
  }
  CHECK(image.hole_pixels < image.covered_pixels / 50);
  CHECK(peak == Approx(peak_reference).epsilon(0.15));
  CHECK(sum == Approx(sum_reference).epsilon(0.05));
}
