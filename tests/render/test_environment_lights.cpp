// Environment map reduction (median cut): power preservation, direction of a point source,
// and a white-furnace check of the reduced lights on a Lambertian sphere.
#include <catch2/catch.hpp>
#include <random>

#include "math/errors.h"
#include "render/environment_lights.h"
#include "render/sphere_renderer.h"
#include "synth/analytic_brdfs.h"

using namespace brdfmap;

namespace {

LatLongImage uniform_map(int width, int height, float value) {
  LatLongImage map;
  map.width = width;
  map.height = height;
  map.rgb.assign(3 * static_cast<std::size_t>(width) * height, value);
  return map;
}

}  // namespace

TEST_CASE("Pixel solid angles of a lat-long map sum to 4 pi") {
  double total = 0.0;
  for (int r = 0; r < 30; ++r) total += 64 * latlong_pixel_solid_angle(r, 64, 30);
  REQUIRE(total == Approx(4.0 * kPi).epsilon(1e-12));
  REQUIRE(latlong_direction(0.5, 0.0).y == Approx(1.0));   // top row: zenith
  REQUIRE(latlong_direction(0.5, 0.5).z == Approx(-1.0));  // centre: behind the sphere
  REQUIRE(latlong_direction(0.75, 0.5).x == Approx(1.0));  // 3/4: +x
  REQUIRE(latlong_direction(0.0, 0.5).z == Approx(1.0));   // edge: towards the camera
}

TEST_CASE("Median cut preserves the total power of the map per channel") {
  std::mt19937_64 random(7);
  std::uniform_real_distribution<float> uniform(0.0f, 1.0f);
  LatLongImage map = uniform_map(48, 24, 0.0f);
  for (auto& v : map.rgb) v = uniform(random) * uniform(random);
  map.rgb[3 * (5 * 48 + 30)] = 500.0f;  // a sun in the red channel
  map.rgb[7] = -0.5f;                   // a filtering artefact: counted as zero
  const Rgb expected = latlong_total_power(map);
  for (const int k : {1, 2, 7, 16, 64, 300}) {
    const auto lights = reduce_environment_median_cut(map, k);
    REQUIRE(static_cast<int>(lights.size()) <= k);
    REQUIRE(!lights.empty());
    const Rgb power = total_power(lights);
    for (int c = 0; c < 3; ++c) REQUIRE(power[c] == Approx(expected[c]).epsilon(1e-9));
    REQUIRE_NOTHROW(validate_lights(lights));
  }
  // More lights than pixels: one light per pixel at most.
  const LatLongImage tiny = uniform_map(4, 2, 1.0f);
  REQUIRE(reduce_environment_median_cut(tiny, 100).size() == 8);
}

TEST_CASE("A point source reduces to a light in its direction") {
  LatLongImage map = uniform_map(64, 32, 0.0f);
  const int column = 40, row = 9;
  for (int c = 0; c < 3; ++c) map.rgb[3 * (row * 64 + column) + c] = 10.0f;
  const auto lights = reduce_environment_median_cut(map, 4);
  REQUIRE(lights.size() == 1);  // every other region is dark and dropped
  const Vec3 expected = latlong_direction((column + 0.5) / 64.0, (row + 0.5) / 32.0);
  REQUIRE(lights[0].direction.dot(expected) == Approx(1.0).epsilon(1e-9));
  REQUIRE(lights[0].radiance[0] * lights[0].solid_angle ==
          Approx(10.0 * latlong_pixel_solid_angle(row, 64, 32)));
}

TEST_CASE("Reduced uniform environment lights a white Lambertian sphere to its albedo") {
  // White furnace: a uniform environment of radiance L gives irradiance pi L, so a Lambertian
  // sphere of albedo rho_d has radiance rho_d L everywhere (up to the reduction's error).
  const LatLongImage map = uniform_map(128, 64, 1.0f);
  const auto lights = reduce_environment_median_cut(map, 256);
  REQUIRE(lights.size() == 256);
  const Lambert lambert({0.8, 0.8, 0.8});
  RenderOptions options;
  options.size = 31;
  const RenderImage image = render_sphere(lambert, lights, options);
  for (int r = 0; r < 31; r += 5) {
    for (int c = 0; c < 31; c += 5) {
      const std::size_t i = image.index(r, c);
      if (!image.on_sphere[i]) continue;
      REQUIRE(image.rgb[3 * i] == Approx(0.8).epsilon(0.03));
    }
  }
}

TEST_CASE("Environment reduction rejects bad input") {
  LatLongImage map = uniform_map(8, 4, 1.0f);
  REQUIRE_THROWS_AS(reduce_environment_median_cut(map, 0), InvalidArgument);
  map.rgb[5] = std::numeric_limits<float>::infinity();
  REQUIRE_THROWS_AS(reduce_environment_median_cut(map, 4), InvalidArgument);
  map.rgb.pop_back();
  REQUIRE_THROWS_AS(reduce_environment_median_cut(map, 4), InvalidArgument);
}
