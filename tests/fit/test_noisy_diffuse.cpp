// Coloured diffuse under detector noise: the robust diffuse separation must not be biased low
// by the noise (a low percentile of raw noisy samples is), because every 0.001 of rho_d error
// becomes a positive specular residual over the whole hemisphere that EM turns into a heavy,
// broad lobe tail. Protects the fix found with the benchmark suite's noisy plastic
// (isotropic GGX alpha 0.12, r0 0.04, rho_d (0.45, 0.12, 0.08), 2 % + 0.003 1/sr noise).
#include <catch2/catch.hpp>

#include <cmath>
#include <cstdio>

#include "fit/accuracy.h"
#include "fit/diffuse_separation.h"
#include "fit/fitter.h"
#include "model/fitted_brdf.h"
#include "synth/analytic_brdfs.h"
#include "synth/sample_table.h"
#include "table/table_interpolator.h"
#include "fit_test_support.h"

using namespace brdfmap;

namespace {

AnisotropicGgx coloured_plastic() { return AnisotropicGgx(test::plastic()); }


}  // namespace

TEST_CASE("Diffuse separation is not biased low by zero-mean noise", "[fit][diffuse]") {
  const AnisotropicGgx truth = coloured_plastic();
  const Rgb expected{0.45, 0.12, 0.08};
  for (std::uint64_t seed : {1002u, 77u}) {
    const Rgb rho_d = estimate_diffuse_albedo(test::noisy_utia_without_grazing(truth, seed));
    for (int c = 0; c < 3; ++c) {
      INFO("seed " << seed << " channel " << c << " rho_d " << rho_d[c]);
      // The raw-sample percentile was 0.011-0.015 low here (about 1.3 noise sigmas).
      CHECK(std::abs(rho_d[c] - expected[c]) < 0.004);
    }
  }
}

TEST_CASE("Noisy coloured-diffuse GGX plastic: the fit beats clamped interpolation in the hole",
          "[fit][diffuse][accuracy]") {
  const AnisotropicGgx truth = coloured_plastic();
  const BrdfTable table = test::noisy_utia_without_grazing(truth, 1002);
  const FitResult result = fit_brdf(table, FitOptions{});
  REQUIRE(result.diagnostics.status != FitStatus::failed);
  const FittedBrdf fitted(result.parameters);
  InterpolatorOptions clamp;
  clamp.clamp_theta_to_edge = true;
  const TableInterpolator interpolation(table, clamp);
  const auto pairs = evaluation_directions(6.0, 15.0);
  const double cutoff = degrees_to_radians(75.0);
  const AccuracyReport fit = measure_accuracy(fitted, truth, pairs, cutoff);
  const AccuracyReport base = measure_accuracy(interpolation, truth, pairs, cutoff);
  std::printf("noisy plastic | fit obs %.4f miss %.4f | interp obs %.4f miss %.4f\n",
              fit.observed.rel_rms_cos, fit.missing.rel_rms_cos, base.observed.rel_rms_cos,
              base.missing.rel_rms_cos);
  // Before the fix: 0.84 missing (interpolation 0.87), 0.53 observed (interpolation 0.30).
  CHECK(fit.missing.rel_rms_cos < 0.6 * base.missing.rel_rms_cos);
  CHECK(fit.observed.rel_rms_cos < 1.25 * base.observed.rel_rms_cos);
}
