// Anisotropic GGX truth at UTIA sampling with theta > 75 deg missing and 2% noise: the fit
// must beat the table's own multilinear interpolation (theta clamped at 75 deg) in the missing
// region, and stay within max(1.25 x its error, 0.15) in the observed region (docs/method.md 5).
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

#include "fit/accuracy.h"
#include "fit/fitter.h"
#include "model/fitted_brdf.h"
#include "synth/analytic_brdfs.h"
#include "synth/sample_table.h"
#include "table/table_interpolator.h"

using namespace brdfmap;

namespace {

struct GgxCase {
  double alpha_x, alpha_y, tangent_deg;
};

const GgxCase kCases[] = {{0.2, 0.2, 0.0}, {0.2, 0.1, 0.0}, {0.1, 0.05, 0.0},
                          {0.4, 0.2, 0.0}, {0.3, 0.1, 30.0}};

BrdfTable utia_table(const AnisotropicGgx& truth) {
  MissingMask mask;
  mask.theta_cutoff_deg = 75.0;
  NoiseOptions noise;
  noise.relative_sigma = 0.02;
  return sample_table(truth, SynthGrid::utia(), mask, noise, 7);
}

AnisotropicGgx make_truth(const GgxCase& c) {
  GgxParameters p;
  p.alpha_x = c.alpha_x;
  p.alpha_y = c.alpha_y;
  p.tangent_angle = degrees_to_radians(c.tangent_deg);
  return AnisotropicGgx(p);
}

}  // namespace

TEST_CASE("GGX at UTIA sampling: the fit beats clamped interpolation in the hole", "[fit][accuracy]") {
  const auto pairs = evaluation_directions(6.0, 15.0);
  const double cutoff = degrees_to_radians(75.0);
  for (const GgxCase& c : kCases) {
    const AnisotropicGgx truth = make_truth(c);
    const BrdfTable table = utia_table(truth);
    const FitResult result = fit_brdf(table, FitOptions{});
    REQUIRE(result.diagnostics.status != FitStatus::failed);
    const FittedBrdf fitted(result.parameters);
    InterpolatorOptions clamp;
    clamp.clamp_theta_to_edge = true;
    const TableInterpolator interpolation(table, clamp);
    const AccuracyReport fit = measure_accuracy(fitted, truth, pairs, cutoff);
    const AccuracyReport base = measure_accuracy(interpolation, truth, pairs, cutoff);
    std::printf("GGX ax %.2f ay %.2f rot %2.0f | fit obs %.4f miss %.4f | interp obs %.4f miss "
                "%.4f | log fit %.4f/%.4f interp %.4f/%.4f\n",
                c.alpha_x, c.alpha_y, c.tangent_deg, fit.observed.rel_rms_cos,
                fit.missing.rel_rms_cos, base.observed.rel_rms_cos, base.missing.rel_rms_cos,
                fit.observed.log_rms, fit.missing.log_rms, base.observed.log_rms,
                base.missing.log_rms);
    INFO("alpha " << c.alpha_x << " / " << c.alpha_y << " rotated " << c.tangent_deg);
    CHECK(base.missing.undefined == 0);
    CHECK(fit.missing.rel_rms_cos < base.missing.rel_rms_cos);
    CHECK(fit.observed.rel_rms_cos <= std::max(1.25 * base.observed.rel_rms_cos, 0.15));
  }
}

TEST_CASE("accuracy table over missing modes and density forms", "[.][accuracy_table]") {
  // Hidden (run with the tag): the full table of the report, one fit per cell. Every cell must
  // fit, and for every material some form and mode must beat clamped interpolation in the hole
  // (the claim the table supports).
  const auto pairs = evaluation_directions(6.0, 15.0);
  const double cutoff = degrees_to_radians(75.0);
  for (const GgxCase& c : kCases) {
    const AnisotropicGgx truth = make_truth(c);
    const BrdfTable table = utia_table(truth);
    InterpolatorOptions clamp;
    clamp.clamp_theta_to_edge = true;
    const AccuracyReport base = measure_accuracy(TableInterpolator(table, clamp), truth, pairs, cutoff);
    std::printf("| %.2f/%.2f rot %2.0f | interp | %.3f | %.3f |\n", c.alpha_x, c.alpha_y,
                c.tangent_deg, base.observed.rel_rms_cos, base.missing.rel_rms_cos);
    double best_missing = std::numeric_limits<double>::infinity();
    for (DensityForm form : {DensityForm::separable, DensityForm::slope_space, DensityForm::projected_disk}) {
      for (MissingMode mode : {MissingMode::prior, MissingMode::em, MissingMode::both}) {
        FitOptions options;
        options.density_form = form;
        options.missing_mode = mode;
        const FitResult result = fit_brdf(table, options);
        INFO(to_string(form) << " " << to_string(mode) << ": " << result.diagnostics.reason);
        REQUIRE(result.diagnostics.status != FitStatus::failed);
        const AccuracyReport a = measure_accuracy(FittedBrdf(result.parameters), truth, pairs, cutoff);
        std::printf("| | %s %s | %.3f | %.3f |\n", to_string(form), to_string(mode),
                    a.observed.rel_rms_cos, a.missing.rel_rms_cos);
        REQUIRE(std::isfinite(a.observed.rel_rms_cos));
        REQUIRE(std::isfinite(a.missing.rel_rms_cos));
        best_missing = std::min(best_missing, a.missing.rel_rms_cos);
      }
    }
    INFO("alpha " << c.alpha_x << " / " << c.alpha_y << " rotated " << c.tangent_deg);
    CHECK(best_missing < base.missing.rel_rms_cos);
  }
}

TEST_CASE("isotropic input gives a nearly constant v(phi) (separable form)", "[fit]") {
  GgxParameters p;
  p.alpha_x = p.alpha_y = 0.25;
  const AnisotropicGgx truth(p);
  const BrdfTable table = utia_table(truth);
  FitOptions options;
  options.density_form = DensityForm::separable;
  const FitResult result = fit_brdf(table, options);
  REQUIRE(result.diagnostics.status != FitStatus::failed);
  const MixtureParameters& v = result.parameters.lobes[0].v;
  ConstrainedGmm gmm{v.weights, v.offset, v.spacing, v.period};
  double lo = INFINITY, hi = 0.0;
  for (int i = 0; i < 72; ++i) {
    const double value = gmm.density(kTwoPi * i / 72.0);
    lo = std::min(lo, value);
    hi = std::max(hi, value);
  }
  std::printf("isotropic: v(phi) ranges over [%.4f, %.4f] (uniform = %.4f)\n", lo, hi, 1.0 / kTwoPi);
  CHECK(hi / lo < 1.15);
}
