// MicrofacetDensity::evaluate_fast (tabulated mixtures, rearranged arithmetic) against
// evaluate (mixtures summed exactly), the reference, over many random half vectors for every
// density form.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

#include "fit_test_support.h"
#include "math/constrained_gmm.h"
#include "model/microfacet_density.h"

using namespace brdfmap;

namespace {

DensityParameters elliptical_lobe(double alpha_x, double alpha_y, double phi0) {
  DensityParameters lobe;
  lobe.form = DensityForm::elliptical;
  lobe.rho_s = 1.7;
  lobe.phi0 = phi0;
  lobe.alpha_x = alpha_x;
  lobe.alpha_y = alpha_y;
  // Means over zeta in (-1, 1), mirrored about 0 as the fitter's profile is.
  lobe.u = test::bump_mixture(24, -1.0, 2.0 / 25.0, 12.5, 5.0);
  // The elliptical form does not read v; it must still be a valid mixture.
  lobe.v = test::bump_mixture(1, 0.0, 1.0, 1.0, 1.0);
  return lobe;
}

DensityParameters slope_lobe() {
  DensityParameters lobe;
  lobe.form = DensityForm::slope_space;
  lobe.rho_s = 1.0;
  lobe.phi0 = -0.9;
  lobe.u = test::bump_mixture(16, -0.85, 0.1, 8.5, 2.0);
  lobe.v = test::bump_mixture(16, -0.68, 0.08, 8.5, 1.2);
  return lobe;
}

/// Half vectors: half uniform over the hemisphere (a tenth of them within 0.6 degrees of the
/// horizon), half within 30 degrees of the normal, where the lobes put their mass.
std::vector<Vec3> half_vectors(int count, unsigned seed) {
  std::vector<Vec3> out = test::random_directions(count / 2, seed);
  std::mt19937 rng(seed + 1);
  std::uniform_real_distribution<double> uniform(0.0, 1.0);
  for (int i = 0; i < count / 2; ++i) {
    const double theta = 0.5236 * uniform(rng);
    const double phi = kTwoPi * uniform(rng);
    out.push_back(direction_from_spherical(theta, phi));
  }
  return out;
}

}  // namespace

TEST_CASE("evaluate_fast matches evaluate within 1e-4 of the peak for every density form",
          "[model][density]") {
  const std::vector<DensityParameters> lobes = {
      elliptical_lobe(0.2, 0.2, 0.0),     // isotropic
      elliptical_lobe(0.35, 0.05, 0.7),   // brushed-like, rotated
      elliptical_lobe(0.6, 0.25, -2.1),
      slope_lobe(),
      test::disk_model_parameters().lobes[0],
      test::separable_model_parameters().lobes[0],
  };
  const std::vector<Vec3> hs = half_vectors(40000, 29);
  for (std::size_t l = 0; l < lobes.size(); ++l) {
    INFO("lobe " << l);
    const MicrofacetDensity density(lobes[l]);
    std::vector<double> exact(hs.size());
    double peak = 0.0;
    for (std::size_t i = 0; i < hs.size(); ++i) {
      exact[i] = density.evaluate(hs[i]);
      peak = std::max(peak, exact[i]);
    }
    REQUIRE(peak > 0.0);
    // The tables' interpolation error is ~1e-5 of their peak (math/constrained_gmm.h); the
    // rearranged arithmetic adds only rounding. Below the horizon guard both are exactly 0.
    double worst = 0.0;
    for (std::size_t i = 0; i < hs.size(); ++i) {
      const double fast = density.evaluate_fast(hs[i]);
      REQUIRE(std::isfinite(fast));
      CHECK(fast >= 0.0);
      if (exact[i] == 0.0 && hs[i].z < 1e-3) CHECK(fast == 0.0);
      worst = std::max(worst, std::fabs(fast - exact[i]) / peak);
    }
    CHECK(worst <= 1e-4);
  }
}

TEST_CASE("evaluate_fast of the elliptical form is the defining formula to the last bits",
          "[model][density]") {
  // The formula of microfacet_density.h written out, with u read from the same table
  // (MixtureLookup): what is left of the difference is the rearranged arithmetic, rounding.
  for (const DensityParameters& lobe :
       {elliptical_lobe(0.3, 0.12, 0.4), elliptical_lobe(0.08, 0.08, 0.0)}) {
    const MicrofacetDensity density(lobe);
    const MixtureLookup u(density.u());
    double worst = 0.0;
    for (const Vec3& h : half_vectors(20000, 5)) {
      if (h.z < 1e-3) continue;
      const SlopeCoordinates xy = slope_coordinates(h, lobe.phi0);
      const double x = xy.x / lobe.alpha_x;
      const double y = xy.y / lobe.alpha_y;
      const double s = x * x + y * y;
      const double cos2 = h.z * h.z;
      const double defined = lobe.rho_s * u(elliptical_coordinate(s)) /
                             (kPi * lobe.alpha_x * lobe.alpha_y *
                              elliptical_profile_factor(s) * cos2 * cos2);
      if (defined == 0.0) {
        CHECK(density.evaluate_fast(h) == 0.0);
        continue;
      }
      worst = std::max(worst, std::fabs(density.evaluate_fast(h) / defined - 1.0));
    }
    CHECK(worst < 1e-12);
  }
}

TEST_CASE("A density built without lookups evaluates exactly, and its lookups do not change the values",
          "[model][density]") {
  // DensityLookups::exact skips the tables: evaluate is the same arithmetic either way, and
  // evaluate_fast falls back to it (to the last bit).
  const std::vector<DensityParameters> lobes = {elliptical_lobe(0.35, 0.05, 0.7), slope_lobe(),
                                                test::separable_model_parameters().lobes[0]};
  const std::vector<Vec3> hs = half_vectors(4000, 41);
  for (std::size_t l = 0; l < lobes.size(); ++l) {
    INFO("lobe " << l);
    const MicrofacetDensity tabulated(lobes[l]);
    const MicrofacetDensity exact(lobes[l], DensityLookups::exact);
    int positive = 0;
    for (const Vec3& h : hs) {
      const double reference = tabulated.evaluate(h);
      REQUIRE(exact.evaluate(h) == reference);
      REQUIRE(exact.evaluate_fast(h) == reference);
      if (reference > 0.0) ++positive;
    }
    CHECK(positive > 100);
  }
}
