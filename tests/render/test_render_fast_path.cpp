// The renderer's fast path (all of a pixel's lights through BrdfFunction::evaluate_view, g(k2)
// shared by them) against the straightforward renderer: every pixel through
// sphere_surface_frame + shade_sphere_point, one evaluate() per pixel and light.
#include <catch2/catch.hpp>
#include <cmath>
#include <limits>

#include "model/fitted_brdf.h"
#include "render/sphere_renderer.h"
#include "render/test_brdfs.h"

using namespace brdfmap;

namespace {

DensityParameters elliptical_lobe(double alpha_x, double alpha_y, double phi0) {
  DensityParameters lobe;
  lobe.form = DensityForm::elliptical;
  lobe.rho_s = 1.0;
  lobe.alpha_x = alpha_x;
  lobe.alpha_y = alpha_y;
  lobe.phi0 = phi0;
  lobe.u = {{0.2, 0.5, 0.9, 0.5, 0.2}, -0.5, 0.25, 0.0};
  lobe.v = {{1.0}, -0.5, 1.0, 1.0};
  return lobe;
}

/// An anisotropic shared lobe (the common fit) and three per-channel lobes.
std::vector<FitParameters> fitted_models() {
  FitParameters shared;
  shared.rho_d = {0.1, 0.15, 0.2};
  shared.fresnel_r0 = {0.3, 0.2, 0.1};
  shared.fresnel_rise = {0.5, 0.6, 0.7};
  shared.lobes = {elliptical_lobe(0.35, 0.12, 0.4)};
  FitParameters per_channel = shared;
  per_channel.lobes = {elliptical_lobe(0.2, 0.2, 0.0), elliptical_lobe(0.3, 0.1, 1.0),
                       elliptical_lobe(0.05, 0.4, -0.7)};
  return {shared, per_channel};
}

/// n lights on a spiral over the whole sphere (some behind it, so some pixels see only part
/// of them), with unequal colours and solid angles.
std::vector<DirectionalLight> spiral_lights(int n) {
  std::vector<DirectionalLight> lights;
  const double golden = kPi * (3.0 - std::sqrt(5.0));
  for (int i = 0; i < n; ++i) {
    const double z = 1.0 - 2.0 * (i + 0.5) / n;
    const double r = std::sqrt(1.0 - z * z);
    DirectionalLight light;
    light.direction = Vec3{r * std::cos(golden * i), r * std::sin(golden * i), z};
    light.radiance = {0.5 + 0.1 * (i % 5), 0.3 + 0.05 * (i % 7), 1.0 - 0.02 * i};
    light.solid_angle = 0.05 + 0.01 * i;
    lights.push_back(light);
  }
  return lights;
}

RenderImage render_per_pixel(const BrdfFunction& brdf, const std::vector<DirectionalLight>& lights,
                             const RenderOptions& options) {
  RenderImage image;
  image.size = options.size;
  const std::size_t pixels = static_cast<std::size_t>(options.size) * options.size;
  image.rgb.assign(3 * pixels, 0.0f);
  image.on_sphere.assign(pixels, 0);
  image.hole.assign(pixels, 0);
  for (int r = 0; r < options.size; ++r) {
    for (int c = 0; c < options.size; ++c) {
      const auto frame = sphere_surface_frame(pixel_center_x(c, options.size),
                                              pixel_center_y(r, options.size),
                                              options.tangent_angle);
      if (!frame) continue;
      const std::size_t i = image.index(r, c);
      image.on_sphere[i] = 1;
      const auto value = shade_sphere_point(brdf, lights, *frame);
      if (!value) {
        image.hole[i] = 1;
        continue;
      }
      for (int ch = 0; ch < 3; ++ch) image.rgb[3 * i + ch] = static_cast<float>((*value)[ch]);
    }
  }
  return image;
}

/// Largest |a - b| / max(|b|, tiny) over the RGB values; the masks must be identical.
double max_relative_difference(const RenderImage& a, const RenderImage& b) {
  REQUIRE(a.size == b.size);
  REQUIRE(a.on_sphere == b.on_sphere);
  REQUIRE(a.hole == b.hole);
  double worst = 0.0;
  for (std::size_t i = 0; i < a.rgb.size(); ++i) {
    const double scale = std::max(std::fabs(static_cast<double>(b.rgb[i])), 1e-30);
    worst = std::max(worst, std::fabs(static_cast<double>(a.rgb[i]) - b.rgb[i]) / scale);
  }
  return worst;
}

// The fast path does the per-light arithmetic of evaluate() in the same order, so the only
// admissible difference is the rounding of the stored float (half an ulp, 2^-24).
constexpr double kFloatRounding = 0x1p-23;

}  // namespace

TEST_CASE("Optimized render equals per-pixel evaluation for fitted models and many lights") {
  for (const FitParameters& parameters : fitted_models()) {
    for (ShadowingEvaluation mode : {ShadowingEvaluation::table, ShadowingEvaluation::direct}) {
      const FittedBrdf brdf(parameters, mode);
      RenderOptions options;
      // The quadrature reference costs ~1 ms per evaluation: keep its image tiny.
      options.size = mode == ShadowingEvaluation::table ? 41 : 9;
      options.threads = 2;
      options.tangent_angle = degrees_to_radians(25.0);
      for (int light_count : {1, 3, 40}) {
        if (mode == ShadowingEvaluation::direct && light_count == 40) continue;
        const std::vector<DirectionalLight> lights = spiral_lights(light_count);
        const RenderImage fast = render_sphere(brdf, lights, options);
        const RenderImage plain = render_per_pixel(brdf, lights, options);
        double total = 0.0;
        for (float v : plain.rgb) total += v;
        INFO("lobes " << parameters.lobes.size() << ", lights " << light_count);
        REQUIRE(total > 0.0);
        CHECK(max_relative_difference(fast, plain) <= kFloatRounding);
      }
    }
  }
}

TEST_CASE("Optimized render keeps the holes of a BRDF without evaluate_view") {
  const FittedBrdf fitted(fitted_models()[0]);
  const test::ThetaCutoffBrdf holey(fitted, degrees_to_radians(70.0));
  RenderOptions options;
  options.size = 37;
  options.threads = 2;
  const std::vector<DirectionalLight> lights = spiral_lights(12);
  const RenderImage fast = render_sphere(holey, lights, options);
  const RenderImage plain = render_per_pixel(holey, lights, options);
  std::size_t holes = 0;
  for (std::uint8_t h : plain.hole) holes += h;
  REQUIRE(holes > 0);
  REQUIRE(fast.hole_pixels == holes);
  CHECK(max_relative_difference(fast, plain) <= kFloatRounding);
}

TEST_CASE("FittedBrdf::evaluate_view equals evaluate light by light") {
  for (const FitParameters& parameters : fitted_models()) {
    const FittedBrdf brdf(parameters);
    const Vec3 k2 = direction_from_spherical(degrees_to_radians(50.0), degrees_to_radians(200.0));
    std::vector<Vec3> k1;
    for (int i = 0; i < 30; ++i) {
      k1.push_back(direction_from_spherical(degrees_to_radians(3.0 * i), degrees_to_radians(37.0 * i)));
    }
    std::vector<Rgb> values(k1.size());
    REQUIRE(brdf.evaluate_view(k2, k1.data(), k1.size(), values.data()));
    for (std::size_t i = 0; i < k1.size(); ++i) {
      const Rgb expected = *brdf.evaluate(k1[i], k2);
      for (int c = 0; c < 3; ++c) {
        // The same operations on the same inputs: equal, not merely close.
        CHECK(values[i][c] == expected[c]);
      }
    }
  }
}
