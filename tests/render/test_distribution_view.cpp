// The plotted observed distribution d recovers the density f of the model that generated the
// table, on the observed cells, and marks the cells beyond the measured elevations unobserved.
#include <catch2/catch.hpp>
#include <cmath>

#include "math/errors.h"
#include "render/distribution_view.h"
#include "synth/sample_table.h"

using namespace brdfmap;

namespace {

FitParameters known_parameters() {
  FitParameters parameters;
  parameters.rho_d = {0.05, 0.08, 0.1};
  parameters.set_schlick({0.6, 0.5, 0.4});
  DensityParameters lobe;
  lobe.form = DensityForm::separable;
  lobe.rho_s = 2.0;
  lobe.u = {{0.5, 0.3, 0.2}, -0.08, 0.08, 0.0};
  lobe.v = {{0.4, 0.1, 0.4, 0.1}, 0.0, kHalfPi, kTwoPi};
  parameters.lobes = {lobe};
  return parameters;
}

}  // namespace

TEST_CASE("Distribution view: d matches f where observed, unobserved beyond the data") {
  const FittedBrdf truth(known_parameters());
  MissingMask mask;
  mask.theta_cutoff_deg = 75.0;
  const BrdfTable table = sample_table(truth, SynthGrid::regular(5.0, 85.0, 15.0), mask);
  DistributionViewOptions options;
  options.theta_bins = 30;
  options.phi_bins = 36;
  const DistributionView view = distribution_view(truth, &table, options);
  REQUIRE(view.theta_h.size() == 30);
  REQUIRE(view.phi_h.size() == 36);
  REQUIRE(view.fitted.size() == 30 * 36);
  REQUIRE(view.observed.size() == view.fitted.size());

  double f_max = 0.0;
  for (const double f : view.fitted) f_max = std::max(f_max, f);
  REQUIRE(f_max > 0.0);
  double error = 0.0, reference = 0.0;
  std::size_t compared = 0;
  for (std::size_t c = 0; c < view.fitted.size(); ++c) {
    const double theta_h = view.theta_h[c / 36];
    if (theta_h - degrees_to_radians(1.5) > degrees_to_radians(75.5)) {
      // theta_i, theta_o <= 75 degrees put the half vector at most 75 degrees from n (the cap
      // is convex), so every cell starting above 75 degrees is unobserved.
      REQUIRE(view.observed_mask[c] == 0);
    }
    if (!view.observed_mask[c] || view.fitted[c] < 0.01 * f_max) continue;
    error += std::fabs(view.observed[c] - view.fitted[c]);
    reference += view.fitted[c];
    ++compared;
  }
  REQUIRE(compared > 100);
  // d is a cell mean of the exact p(h) of each sample, f the value at the cell centre.
  REQUIRE(error / reference < 0.1);
  REQUIRE(view.observed_mask[2 * 36 + 5] == 1);

  const DistributionView without_table = distribution_view(truth, nullptr, options);
  REQUIRE(without_table.observed.empty());
  REQUIRE(without_table.fitted == view.fitted);
  options.theta_bins = 1;
  REQUIRE_THROWS_AS(distribution_view(truth, nullptr, options), InvalidArgument);
}
