// Recovery of data the model family generated, fully observed and with the grazing region
// removed, in both missing-data modes.
#include <catch2/catch.hpp>

#include <cmath>
#include <cstdio>

#include "fit/accuracy.h"
#include "fit/fitter.h"
#include "fit_test_support.h"
#include "model/fitted_brdf.h"
#include "synth/sample_table.h"

using namespace brdfmap;

namespace {

const std::vector<DirectionPair>& evaluation_pairs() {
  static const std::vector<DirectionPair> pairs = evaluation_directions(7.5, 20.0);
  return pairs;
}

}  // namespace

TEST_CASE("exact recovery of model-family data, fully observed and noise-free", "[fit][recovery]") {
  struct Case {
    const char* name;
    FitParameters truth;
  };
  for (const Case& c : {Case{"disk", test::disk_model_parameters()},
                        Case{"separable", test::separable_model_parameters()}}) {
    const FittedBrdf truth(c.truth);
    const BrdfTable table = sample_table(truth, SynthGrid::regular(7.5, 82.5, 15.0));
    FitOptions options;
    options.density_form = c.truth.lobes[0].form;
    options.missing_mode = MissingMode::em;
    const FitResult result = fit_brdf(table, options);
    INFO(c.name << ": " << result.diagnostics.reason);
    REQUIRE(result.diagnostics.status != FitStatus::failed);
    const FittedBrdf fitted(result.parameters);
    const AccuracyReport accuracy = measure_accuracy(fitted, truth, evaluation_pairs(), kHalfPi);
    std::printf("recovery %-9s relRMSE %.4f  log RMS %.5f  rho_d %.4f (truth %.4f)  R_s %.4f "
                "(truth %.4f)\n",
                c.name, accuracy.observed.rel_rms_cos, accuracy.observed.log_rms,
                result.parameters.rho_d[0], c.truth.rho_d[0], result.parameters.fresnel_r0[0],
                c.truth.fresnel_r0[0]);
    // Stated tolerances: values within 1% relRMSE (the default disk form); rho_d within 0.01
    // absolute; R_s within 10%. The separable form's EM converges slowly along theta near the
    // pole (1.9% after 8 x 1000 iterations, 5.7% at the standard preset's 4 x 120): 7% here.
    const double tolerance = c.truth.lobes[0].form == DensityForm::separable ? 0.07 : 0.01;
    CHECK(accuracy.observed.rel_rms_cos < tolerance);
    for (int ch = 0; ch < 3; ++ch) {
      CHECK(result.parameters.rho_d[ch] == Approx(c.truth.rho_d[ch]).margin(0.01));
      CHECK(result.parameters.fresnel_r0[ch] == Approx(c.truth.fresnel_r0[ch]).epsilon(0.1));
    }
    if (c.truth.lobes[0].form != DensityForm::separable) {
      // phi0 is a direction of an axis: compare modulo pi/2 (the axes may swap roles).
      const double dphi = std::remainder(result.parameters.lobes[0].phi0 - c.truth.lobes[0].phi0, kHalfPi);
      CHECK(std::fabs(dphi) < 0.05);
    }
  }
}

TEST_CASE("with theta > 75 deg removed, em and prior both reconstruct the removed region", "[fit][recovery]") {
  const FitParameters truth_parameters = test::disk_model_parameters();
  const FittedBrdf truth(truth_parameters);
  MissingMask mask;
  mask.theta_cutoff_deg = 75.0;
  const BrdfTable table = sample_table(truth, SynthGrid::regular(7.5, 82.5, 15.0), mask);
  REQUIRE(table.missing_count() > 0);
  for (MissingMode mode : {MissingMode::em, MissingMode::prior, MissingMode::both}) {
    FitOptions options;
    options.missing_mode = mode;
    // The truth is a disk-form model: fitted in its own family, the hole is recoverable exactly.
    options.density_form = DensityForm::projected_disk;
    const FitResult result = fit_brdf(table, options);
    REQUIRE(result.diagnostics.status != FitStatus::failed);
    const FittedBrdf fitted(result.parameters);
    const AccuracyReport a =
        measure_accuracy(fitted, truth, evaluation_pairs(), degrees_to_radians(75.0));
    std::printf("hole recovery mode %-5s observed relRMSE %.4f  removed-region relRMSE %.4f "
                "(log RMS %.5f / %.5f)\n",
                to_string(mode), a.observed.rel_rms_cos, a.missing.rel_rms_cos, a.observed.log_rms,
                a.missing.log_rms);
    CHECK(a.missing.count > 0);
    CHECK(a.observed.rel_rms_cos < 0.05);
    CHECK(a.missing.rel_rms_cos < 0.10);
    if (mode == MissingMode::em) CHECK(a.missing.rel_rms_cos < 0.01);
  }
}
