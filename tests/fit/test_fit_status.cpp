// fit_brdf's result contract: statuses instead of throws for numerical trouble, Cancelled from
// the progress callback, InvalidArgument for bad options, diagnostics filled in.
#include <catch2/catch.hpp>

#include <cmath>
#include <limits>

#include "fit/fitter.h"
#include "fit_test_support.h"
#include "math/errors.h"
#include "model/fitted_brdf.h"
#include "synth/analytic_brdfs.h"
#include "synth/sample_table.h"

using namespace brdfmap;

TEST_CASE("a table without observed samples gives a failed result, not a throw", "[fit][status]") {
  BrdfTable table = sample_table(Lambert(Rgb{0.5, 0.5, 0.5}), SynthGrid::regular(30, 60, 90));
  for (BrdfSample& s : table.samples) {
    s.missing = true;
    s.value = {NAN, NAN, NAN};
  }
  const FitResult r = fit_brdf(table, FitOptions{});
  CHECK(r.diagnostics.status == FitStatus::failed);
  CHECK_FALSE(r.diagnostics.reason.empty());
  CHECK(r.diagnostics.missing_samples == table.size());
}

TEST_CASE("a Lambertian table gives a purely diffuse fit with a note", "[fit][status]") {
  const BrdfTable table = sample_table(Lambert(Rgb{0.5, 0.3, 0.2}), SynthGrid::regular(15, 75, 30));
  const FitResult r = fit_brdf(table, FitOptions{});
  REQUIRE(r.diagnostics.status != FitStatus::failed);
  CHECK(r.parameters.rho_d[0] == Approx(0.5).epsilon(1e-6));
  CHECK(r.parameters.rho_d[2] == Approx(0.2).epsilon(1e-6));
  const FittedBrdf fitted(r.parameters);
  const auto f = fitted.evaluate(direction_from_spherical(0.3, 0.0), direction_from_spherical(0.3, kPi));
  REQUIRE(f);
  CHECK((*f)[0] == Approx(0.5 / kPi).epsilon(1e-3));
}

TEST_CASE("the progress callback reports stages and can cancel", "[fit][status]") {
  const FittedBrdf truth(test::disk_model_parameters());
  const BrdfTable table = sample_table(truth, SynthGrid::regular(15, 75, 15));
  // The default (profile auto: the closed form) reports "closed_form" per outer iteration; the
  // mixture reports "em" per inner iteration and traces the objective.
  FitOptions mixture;
  mixture.profile = ProfileMode::mixture;
  for (const auto& [options, stage] : {std::pair{FitOptions{}, std::string("closed_form")},
                                       std::pair{mixture, std::string("em")}}) {
    INFO("stage " << stage);
    int calls = 0;
    bool saw_stage = false;
    double last_fraction = 0.0;
    const FitResult r = fit_brdf(table, options, [&](const FitProgress& p) {
      ++calls;
      saw_stage = saw_stage || p.stage == stage;
      CHECK(p.fraction >= 0.0);
      CHECK(p.fraction <= 1.0);
      // Never backwards, also across the passes of profile auto.
      CHECK(p.fraction >= last_fraction - 1e-12);
      last_fraction = p.fraction;
      // An objective only where the stage has one: the MAP objective in "em", a finite
      // non-negative error in "closed_form" (after its first iteration), none while binning.
      if (p.stage == "em") CHECK(std::isfinite(p.objective));
      if (p.stage == "binning" || p.stage == "diffuse") CHECK(std::isnan(p.objective));
      if (p.stage == "closed_form" && !std::isnan(p.objective)) CHECK(p.objective >= 0.0);
      return true;
    });
    CHECK(last_fraction == 1.0);
    CHECK(calls > 3);
    CHECK(saw_stage);
    if (stage == "em") {
      CHECK(r.diagnostics.inner_iterations > 0);
      CHECK(r.diagnostics.timings_seconds.count("em") == 1);
    } else {
      CHECK(r.diagnostics.timings_seconds.count("closed_form") == 1);
    }
    CHECK(r.diagnostics.objective_trace.size() == static_cast<std::size_t>(r.diagnostics.inner_iterations));
    const std::string cancel_at = stage;
    CHECK_THROWS_AS(fit_brdf(table, options, [&](const FitProgress& p) { return p.stage != cancel_at; }),
                    Cancelled);
  }
  FitOptions bad;
  bad.m_components = -2;
  CHECK_THROWS_AS(fit_brdf(table, bad), InvalidArgument);
}

TEST_CASE("per-channel lobes and a colour specular", "[fit][status]") {
  GgxParameters p;
  p.alpha_x = 0.3;
  p.alpha_y = 0.15;
  p.r0 = {0.9, 0.6, 0.3};  // gold-like colour specular: per-channel R_s
  p.rho_d = {0.02, 0.02, 0.02};
  const AnisotropicGgx truth(p);
  const BrdfTable table = sample_table(truth, SynthGrid::utia());
  for (bool per_channel : {false, true}) {
    FitOptions options;
    options.per_channel_lobe = per_channel;
    options.amplitude = AmplitudeMode::schlick;  // the paper's R_s grid and its range notes
    options.fresnel_range = FresnelRange::metal;
    const FitResult r = fit_brdf(table, options);
    REQUIRE(r.diagnostics.status != FitStatus::failed);
    CHECK(r.parameters.lobes.size() == (per_channel ? 3u : 1u));
    // The channels' R_s keep their order; the blue one leaves the metal range and says so.
    CHECK(r.parameters.fresnel_r0[0] > r.parameters.fresnel_r0[1]);
    CHECK(r.parameters.fresnel_r0[1] > r.parameters.fresnel_r0[2]);
    bool noted = false;
    for (const auto& note : r.diagnostics.notes) noted = noted || note.find("channel b") != std::string::npos;
    CHECK(noted);
  }
}

TEST_CASE("a free amplitude keeps a colour specular's order and reports the physical bound", "[fit][status]") {
  GgxParameters p;
  p.alpha_x = 0.3;
  p.alpha_y = 0.15;
  p.r0 = {0.9, 0.6, 0.3};
  p.rho_d = {0.02, 0.02, 0.02};
  const AnisotropicGgx truth(p);
  const BrdfTable table = sample_table(truth, SynthGrid::utia());
  const FitResult free_fit = fit_brdf(table, FitOptions{});
  REQUIRE(free_fit.diagnostics.status != FitStatus::failed);
  const Rgb& a = free_fit.parameters.fresnel_r0;
  CHECK(a[0] > a[1]);
  CHECK(a[1] > a[2]);
  // Schlick with these r0 stays below 1, and so does the amplitude that reproduces it.
  CHECK_FALSE(free_fit.diagnostics.amplitude_exceeds_bound);

  // The same table 3x brighter than any mirror: the free amplitude follows it and says so; the
  // bounded amplitude stays physical (F <= 1 at every angle) and does not.
  BrdfTable bright = table;
  for (BrdfSample& s : bright.samples) {
    for (double& v : s.value) v *= 3.0;
  }
  const FitResult over = fit_brdf(bright, FitOptions{});
  REQUIRE(over.diagnostics.status != FitStatus::failed);
  CHECK(over.diagnostics.amplitude_exceeds_bound);
  bool noted = false;
  for (const auto& note : over.diagnostics.notes) noted = noted || note.find("physical bound") != std::string::npos;
  CHECK(noted);
  FitOptions bounded;
  bounded.amplitude = AmplitudeMode::bounded;
  const FitResult capped = fit_brdf(bright, bounded);
  REQUIRE(capped.diagnostics.status != FitStatus::failed);
  CHECK_FALSE(capped.diagnostics.amplitude_exceeds_bound);
  for (int c = 0; c < 3; ++c) {
    const double normal = capped.parameters.fresnel_r0[c];
    const double grazing = normal + capped.parameters.fresnel_rise[c];
    CHECK(normal >= 0.0);
    CHECK(normal <= 1.0 + 1e-12);
    CHECK(grazing >= -1e-12);
    CHECK(grazing <= 1.0 + 1e-12);
  }
}
