// Renders of the fitted model: equal to direct per-pixel evaluation of the same FittedBrdf, and
// the fast render (tabulated g) agrees with the reference that recomputes g by quadrature.
#include <catch2/catch.hpp>
#include <cmath>

#include "model/fitted_brdf.h"
#include "render/sphere_renderer.h"

using namespace brdfmap;

namespace {

FitParameters anisotropic_fit() {
  FitParameters parameters;
  parameters.rho_d = {0.04, 0.06, 0.1};
  parameters.set_schlick({0.8, 0.6, 0.3});
  DensityParameters lobe;
  lobe.rho_s = 1.0;
  lobe.u = {{0.6, 0.3, 0.1}, -0.06, 0.07, 0.0};
  // v peaks at phi = 0 and pi: the lobe is wider along the tangent than across it.
  lobe.v = {{0.35, 0.15, 0.35, 0.15}, -kHalfPi, kHalfPi, kTwoPi};
  parameters.lobes = {lobe};
  return parameters;
}

}  // namespace

TEST_CASE("Rendered fitted model equals direct per-pixel evaluation") {
  const FittedBrdf fitted(anisotropic_fit());
  const std::vector<DirectionalLight> lights = {
      directional_light_from_degrees(20.0, 45.0, {1.0, 1.0, 1.0}, 0.5),
      directional_light_from_degrees(65.0, 190.0, {0.2, 0.4, 0.8}, 1.0)};
  RenderOptions options;
  options.size = 40;
  options.threads = 2;
  options.tangent_angle = degrees_to_radians(-30.0);
  const RenderImage image = render_sphere(fitted, lights, options);
  REQUIRE(image.hole_pixels == 0);
  for (int r = 0; r < image.size; ++r) {
    for (int c = 0; c < image.size; ++c) {
      const std::size_t i = image.index(r, c);
      const auto frame = sphere_surface_frame(pixel_center_x(c, image.size),
                                              pixel_center_y(r, image.size), options.tangent_angle);
      REQUIRE(frame.has_value() == static_cast<bool>(image.on_sphere[i]));
      if (!frame) continue;
      const Vec3 k2 = frame->to_local({0.0, 0.0, 1.0});
      Rgb expected{0.0, 0.0, 0.0};
      for (const auto& light : lights) {
        const Vec3 k1 = frame->to_local(light.direction);
        if (k1.z <= 0.0 || k2.z <= 0.0) continue;
        const Rgb f = *fitted.evaluate(k1, k2);
        for (int ch = 0; ch < 3; ++ch) {
          expected[ch] += f[ch] * light.radiance[ch] * light.solid_angle * k1.z;
        }
      }
      for (int ch = 0; ch < 3; ++ch) {
        REQUIRE(image.rgb[3 * i + ch] == Approx(expected[ch]).epsilon(1e-6).margin(1e-12));
      }
    }
  }
}

TEST_CASE("Fitted render with tabulated g matches the quadrature reference") {
  const FitParameters parameters = anisotropic_fit();
  const FittedBrdf fast(parameters, ShadowingEvaluation::table);
  const FittedBrdf reference(parameters, ShadowingEvaluation::direct);
  RenderOptions options;
  options.size = 16;  // small: the reference evaluates two quadratures per pixel
  options.threads = 2;
  for (const double light_theta : {5.0, 55.0}) {
    const std::vector<DirectionalLight> lights = {directional_light_from_degrees(light_theta, 0.0)};
    const RenderImage a = render_sphere(fast, lights, options);
    const RenderImage b = render_sphere(reference, lights, options);
    double difference = 0.0, total = 0.0;
    for (std::size_t i = 0; i < a.rgb.size(); ++i) {
      difference += std::fabs(a.rgb[i] - b.rgb[i]);
      total += b.rgb[i];
    }
    REQUIRE(total > 0.0);
    // g is smooth in k (docs/method.md section 1), so its table is accurate to well under 1%.
    REQUIRE(difference / total < 0.01);
  }
}
