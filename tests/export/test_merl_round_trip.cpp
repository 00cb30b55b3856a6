#include <catch2/catch.hpp>

#include <cmath>

#include "export/merl_writer.h"
#include "export_test_support.h"
#include "formats/merl_format.h"
#include "math/errors.h"
#include "model/fitted_brdf.h"

using namespace brdfmap;

namespace {

/// Largest relative difference between the table read back and `expected` at its samples.
double largest_relative_error(const BrdfTable& table, const BrdfFunction& expected) {
  double worst = 0.0;
  for (const BrdfSample& s : table.samples) {
    const Vec3 k1 = direction_from_spherical(s.theta_i, s.phi_i);
    const Vec3 k2 = direction_from_spherical(s.theta_o, s.phi_o);
    const Rgb value = *expected.evaluate(k1, k2);
    for (int c = 0; c < 3; ++c) {
      worst = std::max(worst, std::abs(s.value[c] - value[c]) / (std::abs(value[c]) + 1e-6));
    }
  }
  return worst;
}

}  // namespace

TEST_CASE("an isotropic fit written as MERL reads back exactly", "[export][merl]") {
  const FittedBrdf brdf(
      test::model_with(test::elliptical_lobe(0.1, 0.1, 0.0), {0.3, 0.2, 0.1}, {0.05, 0.05, 0.05}));
  const std::string bytes = merl_bytes(brdf);
  REQUIRE(bytes.size() == kMerlFileBytes);
  const BrdfTable table = read_merl_table(bytes, "<round trip>");
  REQUIRE(table.samples.size() > 1000000);
  for (const BrdfSample& s : table.samples) REQUIRE_FALSE(s.missing);
  // Only the directions' round trip through angles separates the two.
  CHECK(largest_relative_error(table, brdf) < 1e-6);
}

TEST_CASE("an anisotropic fit is written as its azimuthal average", "[export][merl]") {
  const FittedBrdf brdf(
      test::model_with(test::elliptical_lobe(0.3, 0.1, 0.0), {0.1, 0.1, 0.1}, {0.5, 0.5, 0.5}));
  MerlWriteOptions options;
  options.average_azimuths = true;
  options.azimuths = 4;
  const BrdfTable table = read_merl_table(merl_bytes(brdf, options), "<round trip>");
  // At phi_h = 0 the stored value is the mean over phi_h = 0, 90, 180, 270 deg.
  const BrdfSample& s = table.samples[table.samples.size() / 3];
  const Vec3 k1 = direction_from_spherical(s.theta_i, s.phi_i);
  const Vec3 k2 = direction_from_spherical(s.theta_o, s.phi_o);
  const Vec3 h = half_vector(k1, k2);
  const Spherical hs = spherical_from_direction(h);
  // Rotating a pair about the normal turns phi_h and keeps the difference angles.
  auto turned = [](const Vec3& k, double angle) {
    return Vec3{k.x * std::cos(angle) - k.y * std::sin(angle), k.x * std::sin(angle) + k.y * std::cos(angle), k.z};
  };
  Rgb mean{0.0, 0.0, 0.0};
  for (int a = 0; a < 4; ++a) {
    const double angle = a * kHalfPi - hs.phi;
    const Rgb v = *brdf.evaluate(turned(k1, angle), turned(k2, angle));
    for (int c = 0; c < 3; ++c) mean[c] += v[c] / 4.0;
  }
  for (int c = 0; c < 3; ++c) CHECK(s.value[c] == Approx(mean[c]).epsilon(1e-6));
  CHECK_THROWS_AS(merl_bytes(brdf, MerlWriteOptions{true, 0, 1}), InvalidArgument);
}
