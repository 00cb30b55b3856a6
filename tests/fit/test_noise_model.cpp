// The noise model var = sigma_a^2 + sigma_r^2 f^2 estimated from a fit's residuals
// (fit/noise_model.h), and the fitter's noise-weighted GGX refit (`--noise-weighting`).
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <random>

#include "fit/accuracy.h"
#include "fit/fit_options.h"
#include "fit/fitter.h"
#include "fit/noise_model.h"
#include "math/errors.h"
#include "model/fitted_brdf.h"
#include "model/model_parameters.h"
#include "synth/analytic_brdfs.h"
#include "fit_test_support.h"

using namespace brdfmap;

namespace {

/// The samples of `table` as the fitter prepares them (directions, cos^2 theta_i weight).
std::vector<PreparedSample> prepared(const BrdfTable& table) {
  std::vector<PreparedSample> out;
  for (const BrdfSample& s : table.samples) {
    if (s.missing) continue;
    PreparedSample p;
    p.k1 = direction_from_spherical(s.theta_i, s.phi_i);
    p.k2 = direction_from_spherical(s.theta_o, s.phi_o);
    p.h = (p.k1 + p.k2).normalized();
    p.cos_d = p.k1.dot(p.h);
    p.weight = std::cos(s.theta_i) * std::cos(s.theta_i);
    p.value = s.value;
    out.push_back(p);
  }
  return out;
}

/// The truth's values with Gaussian noise of variance sigma_a^2 + sigma_r^2 f^2.
std::vector<PreparedSample> with_noise(std::vector<PreparedSample> samples, const BrdfFunction& truth,
                                       double sigma_a, double sigma_r, unsigned seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> z(0.0, 1.0);
  for (PreparedSample& s : samples) {
    const Rgb f = *truth.evaluate(s.k1, s.k2);
    for (int c = 0; c < 3; ++c) s.value[c] = f[c] + std::sqrt(sigma_a * sigma_a + sigma_r * sigma_r * f[c] * f[c]) * z(rng);
  }
  return samples;
}

double missing_error(const FitParameters& fitted, const BrdfFunction& truth) {
  return measure_accuracy(FittedBrdf(fitted), truth, evaluation_directions(), degrees_to_radians(75.0))
      .missing.rel_rms_cos;
}

}  // namespace

TEST_CASE("noise model: sigma_a and sigma_r are recovered from the residuals of the truth", "[fit][noise]") {
  const AnisotropicGgx truth(test::plastic());
  const std::vector<PreparedSample> clean = prepared(test::utia_without_grazing(truth));
  for (const auto& [sigma_a, sigma_r] : {std::pair{0.003, 0.02}, std::pair{0.01, 0.0}, std::pair{0.0, 0.05}}) {
    INFO("sigma_a " << sigma_a << ", sigma_r " << sigma_r);
    const NoiseEstimate e = estimate_noise(with_noise(clean, truth, sigma_a, sigma_r, 11), truth);
    REQUIRE(e.noise.valid);
    CHECK(e.noise.additive_sigma == Approx(sigma_a).margin(0.05 * std::max(sigma_a, 0.003)));
    CHECK(e.noise.relative_sigma == Approx(sigma_r).margin(0.05 * std::max(sigma_r, 0.02)));
    REQUIRE(e.weights.size() == clean.size());
    // The weights are cos^2 theta_i over the variance (times the mean variance): the brightest
    // samples are trusted least when the noise grows with the value.
    double brightest = 0.0, darkest = 1e300;
    std::size_t bright = 0, dark = 0;
    for (std::size_t i = 0; i < clean.size(); ++i) {
      const double f = (*truth.evaluate(clean[i].k1, clean[i].k2))[0];
      if (clean[i].weight < 0.99) continue;  // theta_i = 0 only: equal cos^2
      if (f > brightest) { brightest = f; bright = i; }
      if (f < darkest) { darkest = f; dark = i; }
    }
    if (sigma_r > 0.0) {
      CHECK(e.weights[bright] < 0.5 * e.weights[dark]);
    } else {
      CHECK(e.weights[bright] == Approx(e.weights[dark]).epsilon(0.05));
    }
    INFO("estimated sigma_a " << e.noise.additive_sigma << ", sigma_r " << e.noise.relative_sigma);
    CHECK(std::all_of(e.weights.begin(), e.weights.end(), [](double w) { return std::isfinite(w) && w >= 0.0; }));
  }
  // Residuals at rounding: no noise to model, no weights.
  const NoiseEstimate exact = estimate_noise(clean, truth);
  CHECK_FALSE(exact.noise.valid);
  CHECK(exact.weights.empty());
  // Relative noise only on a table whose darkest samples are near 0: the variance floor keeps
  // every weight bounded (at most 1 / kNoiseVarianceFloor times a mean sample's).
  GgxParameters metal = test::copper(0.2, 0.2, 0.0);
  metal.rho_d = {0.0, 0.0, 0.0};
  const AnisotropicGgx dark_metal(metal);
  const NoiseEstimate relative_only =
      estimate_noise(with_noise(prepared(test::utia_without_grazing(dark_metal)), dark_metal, 0.0, 0.03, 12), dark_metal);
  REQUIRE(relative_only.noise.valid);
  double largest = 0.0, mean = 0.0;
  for (double w : relative_only.weights) {
    largest = std::max(largest, w);
    mean += w / relative_only.weights.size();
  }
  INFO("largest weight " << largest << ", mean " << mean);
  CHECK(largest <= 1.0 / kNoiseVarianceFloor + 1e-9);
  CHECK(largest > mean);
}

TEST_CASE("noise weighting: the noisy GGX plastic is refitted and extrapolates far better", "[fit][noise]") {
  const AnisotropicGgx truth(test::plastic());
  const BrdfTable table = test::noisy_utia_without_grazing(truth, 1002);
  const FitResult weighted = fit_brdf(table, FitOptions{});
  FitOptions off;
  off.noise_weighting = NoiseWeighting::off;
  const FitResult unweighted = fit_brdf(table, off);
  REQUIRE(weighted.diagnostics.status != FitStatus::failed);
  REQUIRE(unweighted.diagnostics.status != FitStatus::failed);
  INFO(weighted.diagnostics.tail_reason);
  REQUIRE(is_ggx_profile(weighted.parameters.lobes.at(0)));
  const NoiseDiagnostics& n = weighted.diagnostics.noise;
  CHECK(n.estimated);
  CHECK(n.weighted);
  // The table's noise: 2 % relative, then 0.003 1/sr additive.
  CHECK(n.additive_sigma == Approx(0.003).epsilon(0.1));
  CHECK(n.relative_sigma == Approx(0.02).epsilon(0.1));
  CHECK_FALSE(unweighted.diagnostics.noise.estimated);
  // In the hole (theta above 75 deg, never observed) the weighted fit is several times closer
  // to the truth (measured: 2.1e-4 against 4.0e-3), and its roughness within 1e-4.
  const double e_weighted = missing_error(weighted.parameters, truth);
  const double e_unweighted = missing_error(unweighted.parameters, truth);
  INFO("missing region: weighted " << e_weighted << ", unweighted " << e_unweighted);
  CHECK(e_weighted < 0.25 * e_unweighted);
  const DensityParameters& lobe = weighted.parameters.lobes.at(0);
  CHECK(lobe.alpha_x / std::sqrt(lobe.profile_beta) == Approx(0.12).margin(1e-4));
  // On the samples themselves it costs a fraction of a percent.
  CHECK(weighted.diagnostics.quality.rel_rms_cos < 1.01 * unweighted.diagnostics.quality.rel_rms_cos);
}

TEST_CASE("noise weighting: an exact table is not weighted", "[fit][noise]") {
  const AnisotropicGgx truth(test::plastic());
  const FitResult r = fit_brdf(test::utia_without_grazing(truth), FitOptions{});
  REQUIRE(r.diagnostics.status != FitStatus::failed);
  REQUIRE(is_ggx_profile(r.parameters.lobes.at(0)));
  CHECK_FALSE(r.diagnostics.noise.estimated);
  CHECK_FALSE(r.diagnostics.noise.weighted);
}

TEST_CASE("noise weighting: the option parses its names and refuses others", "[options]") {
  CHECK(parse_enum<NoiseWeighting>("auto") == NoiseWeighting::automatic);
  CHECK(parse_enum<NoiseWeighting>("off") == NoiseWeighting::off);
  CHECK(std::string(to_string(NoiseWeighting::automatic)) == "auto");
  CHECK(std::string(to_string(NoiseWeighting::off)) == "off");
  CHECK_THROWS_AS(parse_enum<NoiseWeighting>("on"), InvalidArgument);
}
