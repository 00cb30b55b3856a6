// Properties of the sphere renderer (docs/method.md section 3): the cosine law on a Lambertian
// sphere, agreement with direct per-pixel evaluation, the hole rule, the tangent field.
#include <catch2/catch.hpp>
#include <cmath>
#include <stdexcept>

#include "math/errors.h"
#include "render/sphere_renderer.h"
#include "synth/analytic_brdfs.h"
#include "test_brdfs.h"

using namespace brdfmap;

namespace {

Vec3 sphere_normal(int row, int column, int size) {
  const double x = pixel_center_x(column, size), y = pixel_center_y(row, size);
  return {x, y, std::sqrt(std::max(0.0, 1.0 - x * x - y * y))};
}

double pixel_luminance(const RenderImage& image, std::size_t i) {
  return 0.2126 * image.rgb[3 * i] + 0.7152 * image.rgb[3 * i + 1] + 0.0722 * image.rgb[3 * i + 2];
}

/// Orientation (degrees in [0, 180)) of the principal axis of the bright part of the image.
double highlight_axis_degrees(const RenderImage& image) {
  double peak = 0.0;
  for (std::size_t i = 0; i < image.hole.size(); ++i)
    peak = std::max(peak, pixel_luminance(image, i));
  double sw = 0, sx = 0, sy = 0, sxx = 0, syy = 0, sxy = 0;
  for (int r = 0; r < image.size; ++r) {
    for (int c = 0; c < image.size; ++c) {
      const double w = pixel_luminance(image, image.index(r, c));
      if (w < 0.1 * peak) continue;
      const double x = pixel_center_x(c, image.size), y = pixel_center_y(r, image.size);
      sw += w, sx += w * x, sy += w * y, sxx += w * x * x, syy += w * y * y, sxy += w * x * y;
    }
  }
  const double mx = sx / sw, my = sy / sw;
  const double cxx = sxx / sw - mx * mx, cyy = syy / sw - my * my, cxy = sxy / sw - mx * my;
  double angle = radians_to_degrees(0.5 * std::atan2(2.0 * cxy, cxx - cyy));
  if (angle < 0.0) angle += 180.0;
  return angle;
}

double axis_difference_degrees(double a, double b) {
  const double d = std::fmod(std::fabs(a - b), 180.0);
  return std::min(d, 180.0 - d);
}

}  // namespace

TEST_CASE("Lambertian sphere follows rho_d / pi cos(theta) L omega at every pixel") {
  const Rgb rho_d{0.5, 0.3, 0.2};
  const Lambert lambert(rho_d);
  const DirectionalLight light = directional_light_from_degrees(40.0, 30.0, {2.0, 1.0, 0.5}, 0.1);
  RenderOptions options;
  options.size = 96;
  const RenderImage image = render_sphere(lambert, {light}, options);
  REQUIRE(image.size == 96);
  REQUIRE(image.hole_pixels == 0);

  std::size_t lit = 0, dark_on_sphere = 0;
  for (int r = 0; r < image.size; ++r) {
    for (int c = 0; c < image.size; ++c) {
      const std::size_t i = image.index(r, c);
      const double x = pixel_center_x(c, image.size), y = pixel_center_y(r, image.size);
      const bool on_sphere = x * x + y * y <= 1.0;
      REQUIRE(static_cast<bool>(image.on_sphere[i]) == on_sphere);
      const double cos_theta = sphere_normal(r, c, image.size).dot(light.direction);
      for (int ch = 0; ch < 3; ++ch) {
        const double expected = on_sphere ? rho_d[ch] / kPi * std::max(0.0, cos_theta) *
                                                light.radiance[ch] * light.solid_angle
                                          : 0.0;
        REQUIRE(image.rgb[3 * i + ch] == Approx(expected).epsilon(1e-6).margin(1e-12));
      }
      if (!on_sphere) continue;
      // The terminator: exactly where n . l changes sign.
      if (cos_theta <= 0.0) {
        ++dark_on_sphere;
        REQUIRE(image.rgb[3 * i] == 0.0f);
      } else {
        ++lit;
        REQUIRE(image.rgb[3 * i] > 0.0f);
      }
    }
  }
  // A light 40 degrees off the view axis leaves a crescent of the visible disc in shadow.
  REQUIRE(lit > 0);
  REQUIRE(dark_on_sphere > 0);
  REQUIRE(lit + dark_on_sphere == image.covered_pixels);
}

TEST_CASE("Light at the view direction lights the whole disc with the cosine law") {
  const Lambert lambert({1.0, 1.0, 1.0});
  RenderOptions options;
  options.size = 33;  // odd: the centre pixel sits at the sphere centre
  const RenderImage image =
      render_sphere(lambert, {directional_light_from_degrees(0.0, 0.0)}, options);
  const std::size_t centre = image.index(16, 16);
  REQUIRE(image.rgb[3 * centre] == Approx(1.0 / kPi).epsilon(1e-6));
  for (std::size_t i = 0; i < image.on_sphere.size(); ++i) {
    if (image.on_sphere[i]) REQUIRE(image.rgb[3 * i] > 0.0f);
  }
}

TEST_CASE("The pixel frame is the documented tangent field, orthonormal and right-handed") {
  // sphere_frame.h: t0 = normalize(x_axis - (x_axis . n) n), t = cos(a) t0 + sin(a) (n x t0),
  // b = n x t, evaluated here with normalize() at every step; the frame's closed form must give
  // the same vectors.
  const double angle = GENERATE(0.0, 0.7, -2.0);
  const double c = std::cos(angle), s = std::sin(angle);
  double worst = 0.0;
  int checked = 0;
  for (int row = 0; row < 97; ++row) {
    for (int column = 0; column < 97; ++column) {
      const double x = pixel_center_x(column, 97), y = pixel_center_y(row, 97);
      const auto frame = sphere_surface_frame(x, y, c, s);
      if (x * x + y * y > 1.0) {
        CHECK_FALSE(frame);
        continue;
      }
      REQUIRE(frame);
      const Vec3 n{x, y, std::sqrt(std::max(0.0, 1.0 - x * x - y * y))};
      const Vec3 t0 = (Vec3{1.0, 0.0, 0.0} - n * n.x).normalized();
      const Vec3 t = (t0 * c + n.cross(t0) * s).normalized();
      const Vec3 b = n.cross(t);
      for (const Vec3& d : {frame->normal - n, frame->tangent - t, frame->bitangent - b}) {
        worst = std::max(worst, d.length());
      }
      worst = std::max({worst, std::abs(frame->tangent.length() - 1.0),
                        std::abs(frame->bitangent.length() - 1.0),
                        std::abs(frame->tangent.dot(frame->normal)),
                        std::abs(frame->tangent.cross(frame->bitangent).dot(frame->normal) - 1.0)});
      ++checked;
    }
  }
  INFO("angle " << angle << ": largest departure " << worst);
  CHECK(checked > 7000);
  // Rounding only (a wrong closed form is off by order 1).
  CHECK(worst < 1e-12);
  // The sphere's centre: t = (cos a, sin a, 0).
  const auto centre = sphere_surface_frame(0.0, 0.0, c, s);
  REQUIRE(centre);
  CHECK(centre->tangent.x == Approx(c).margin(1e-15));
  CHECK(centre->tangent.y == Approx(s).margin(1e-15));
}

TEST_CASE("Rendered anisotropic model equals direct per-pixel evaluation") {
  GgxParameters parameters;
  parameters.alpha_x = 0.15;
  parameters.alpha_y = 0.4;
  parameters.r0 = {0.9, 0.6, 0.3};
  parameters.rho_d = {0.05, 0.1, 0.2};
  const AnisotropicGgx ggx(parameters);
  const std::vector<DirectionalLight> lights = {
      directional_light_from_degrees(10.0, 0.0, {1.0, 1.0, 1.0}, 0.05),
      directional_light_from_degrees(70.0, 200.0, {0.5, 2.0, 1.0}, 0.2),
      directional_light_from_degrees(120.0, 90.0, {3.0, 3.0, 3.0}, 0.01)};
  RenderOptions options;
  options.size = 48;
  options.tangent_angle = degrees_to_radians(25.0);
  const RenderImage image = render_sphere(ggx, lights, options);
  const double a = options.tangent_angle;
  for (int r = 0; r < image.size; ++r) {
    for (int c = 0; c < image.size; ++c) {
      const std::size_t i = image.index(r, c);
      if (!image.on_sphere[i]) continue;
      // Frame written out independently of sphere_frame.cpp: t0 = normalize(x - n_x n).
      const Vec3 n = sphere_normal(r, c, image.size);
      const Vec3 t0 = (Vec3{1, 0, 0} - n * n.x).normalized();
      const Vec3 t = t0 * std::cos(a) + n.cross(t0) * std::sin(a);
      const Vec3 b = n.cross(t);
      const Vec3 k2{t.z, b.z, n.z};
      Rgb expected{0, 0, 0};
      for (const auto& light : lights) {
        const Vec3 k1{light.direction.dot(t), light.direction.dot(b), light.direction.dot(n)};
        if (k1.z <= 0.0) continue;
        const Rgb f = *ggx.evaluate(k1, k2);
        for (int ch = 0; ch < 3; ++ch) {
          expected[ch] += f[ch] * light.radiance[ch] * light.solid_angle * k1.z;
        }
      }
      for (int ch = 0; ch < 3; ++ch) {
        REQUIRE(image.rgb[3 * i + ch] == Approx(expected[ch]).epsilon(1e-5).margin(1e-9));
      }
    }
  }
}

TEST_CASE("Thread count does not change the image") {
  const AnisotropicWard ward(WardParameters{});
  const std::vector<DirectionalLight> lights = {directional_light_from_degrees(30.0, 60.0)};
  RenderOptions options;
  options.size = 40;
  const RenderImage single = render_sphere(ward, lights, options);
  options.threads = 3;
  const RenderImage multi = render_sphere(ward, lights, options);
  REQUIRE(single.rgb == multi.rgb);
  REQUIRE(single.on_sphere == multi.on_sphere);
}

TEST_CASE("Holes are exactly the pixels whose lit light or view direction exceeds 75 degrees") {
  const AnisotropicWard ward(WardParameters{});
  const double cutoff = degrees_to_radians(75.0);
  const test::ThetaCutoffBrdf measured(ward, cutoff);
  for (const double light_theta : {0.0, 50.0}) {
    const DirectionalLight light = directional_light_from_degrees(light_theta, 120.0);
    RenderOptions options;
    options.size = 64;
    const RenderImage holes = render_sphere(measured, {light}, options);
    const RenderImage complete = render_sphere(ward, {light}, options);
    REQUIRE(complete.hole_pixels == 0);
    std::size_t expected_holes = 0;
    for (int r = 0; r < options.size; ++r) {
      for (int c = 0; c < options.size; ++c) {
        const std::size_t i = holes.index(r, c);
        if (!holes.on_sphere[i]) {
          REQUIRE(holes.hole[i] == 0);
          continue;
        }
        const Vec3 n = sphere_normal(r, c, options.size);
        const double cos_light = n.dot(light.direction);
        const bool lit = cos_light > 0.0 && n.z > 0.0;
        const bool expect_hole = lit && (n.z < std::cos(cutoff) || cos_light < std::cos(cutoff));
        expected_holes += expect_hole;
        REQUIRE(static_cast<bool>(holes.hole[i]) == expect_hole);
        if (!expect_hole) {
          // Outside the holes the measured render equals the complete one.
          REQUIRE(holes.rgb[3 * i] == complete.rgb[3 * i]);
        } else {
          REQUIRE(holes.rgb[3 * i] == 0.0f);
        }
      }
    }
    REQUIRE(expected_holes > 0);
    REQUIRE(holes.hole_pixels == expected_holes);
  }
}

TEST_CASE("Rotating the tangent field rotates an anisotropic highlight") {
  WardParameters parameters;
  parameters.alpha_x = 0.05;  // narrow along the tangent: the highlight stretches along b
  parameters.alpha_y = 0.25;
  parameters.rho_d = {0.0, 0.0, 0.0};
  const AnisotropicWard ward(parameters);
  const std::vector<DirectionalLight> headlight = {directional_light_from_degrees(0.0, 0.0)};
  RenderOptions options;
  options.size = 128;
  for (const double angle : {0.0, 30.0, 90.0, 135.0}) {
    options.tangent_angle = degrees_to_radians(angle);
    const double axis = highlight_axis_degrees(render_sphere(ward, headlight, options));
    REQUIRE(axis_difference_degrees(axis, angle + 90.0) < 3.0);
  }
}

TEST_CASE("An isotropic material does not change when the tangent field turns") {
  WardParameters parameters;
  parameters.alpha_x = 0.15;
  parameters.alpha_y = 0.15;
  const AnisotropicWard ward(parameters);
  const std::vector<DirectionalLight> lights = {directional_light_from_degrees(35.0, 10.0),
                                                directional_light_from_degrees(60.0, 250.0)};
  RenderOptions options;
  options.size = 48;
  const RenderImage base = render_sphere(ward, lights, options);
  options.tangent_angle = 1.1;
  const RenderImage turned = render_sphere(ward, lights, options);
  for (std::size_t i = 0; i < base.rgb.size(); ++i) {
    REQUIRE(turned.rgb[i] == Approx(base.rgb[i]).epsilon(1e-5).margin(1e-9));
  }
}

TEST_CASE("Renderer validates its inputs, propagates errors and can be cancelled") {
  const Lambert lambert({0.5, 0.5, 0.5});
  const std::vector<DirectionalLight> lights = {directional_light_from_degrees(0.0, 0.0)};
  RenderOptions options;
  options.size = 0;
  REQUIRE_THROWS_AS(render_sphere(lambert, lights, options), InvalidArgument);
  options.size = 16;
  options.threads = -1;
  REQUIRE_THROWS_AS(render_sphere(lambert, lights, options), InvalidArgument);
  options.threads = 2;
  DirectionalLight bad = lights[0];
  bad.solid_angle = 0.0;
  REQUIRE_THROWS_AS(render_sphere(lambert, {bad}, options), InvalidArgument);
  REQUIRE_THROWS_AS(directional_light_from_degrees(190.0, 0.0), InvalidArgument);
  const test::ThrowingBrdf throwing;
  REQUIRE_THROWS_AS(render_sphere(throwing, lights, options), std::runtime_error);
  options.keep_going = [] { return false; };
  REQUIRE_THROWS_AS(render_sphere(lambert, lights, options), Cancelled);
}
