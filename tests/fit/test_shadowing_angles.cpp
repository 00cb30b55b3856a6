// The angles of the shadowing lookup: fast_atan2 against std::atan2, and ShadowingTable::g
// against the interpolation at the libm angles (spherical_from_direction), its former values.
#include <catch2/catch.hpp>

#include <cmath>
#include <random>

#include "fit_test_support.h"
#include "math/fast_atan2.h"
#include "model/shadowing_table.h"

using namespace brdfmap;

TEST_CASE("fast_atan2 is within 1e-9 rad of std::atan2", "[model][angles]") {
  std::mt19937 rng(17);
  std::uniform_real_distribution<double> uniform(-1.0, 1.0);
  double worst = 0.0;
  for (int i = 0; i < 200000; ++i) {
    // Scales from 1e-6 to 1e6 and both signs; the branch points tan(pi/8) and 1 are covered.
    const double scale = std::pow(10.0, 6.0 * uniform(rng));
    const double y = uniform(rng) * scale;
    const double x = uniform(rng) * scale;
    worst = std::max(worst, std::fabs(fast_atan2(y, x) - std::atan2(y, x)));
  }
  CHECK(worst < 1e-9);
  // The axes and diagonals.
  for (double y : {-1.0, 0.0, 1.0}) {
    for (double x : {-1.0, 0.0, 1.0}) {
      if (x == 0.0 && y == 0.0) continue;
      CHECK(fast_atan2(y, x) == Approx(std::atan2(y, x)).margin(1e-12));
    }
  }
  CHECK(fast_atan2(0.0, 0.0) == 0.0);
  CHECK(fast_atan2(0.41421356237309504880, 1.0) == Approx(kPi / 8.0).margin(1e-12));
}

TEST_CASE("ShadowingTable::g equals the interpolation at the libm angles", "[model][angles]") {
  DensityParameters lobe;
  lobe.form = DensityForm::elliptical;
  lobe.alpha_x = lobe.alpha_y = 0.25;
  lobe.u = test::bump_mixture(24, -1.0, 2.0 / 25.0, 12.5, 5.0);
  // The elliptical form does not read v; it must still be a valid mixture.
  lobe.v = test::bump_mixture(1, 0.0, 1.0, 1.0, 1.0);
  const std::vector<DensityParameters> lobes = {
      lobe, test::disk_model_parameters().lobes[0], test::separable_model_parameters().lobes[0]};
  for (const DensityParameters& parameters : lobes) {
    const MicrofacetDensity density(parameters);
    const ShadowingTable table(density);
    for (const Vec3& k : test::random_directions(5000, 41)) {
      const Spherical s = spherical_from_direction(k);
      const double before = table.g_at(s.theta, s.phi);
      CHECK(table.g(k) == Approx(before).epsilon(1e-8));
      // Not normalised: the same direction at another length.
      CHECK(table.g(k * 3.5) == Approx(before).epsilon(1e-8));
    }
  }
}
