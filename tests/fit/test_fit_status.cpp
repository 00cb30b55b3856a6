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
  int calls = 0;
  bool saw_em = false;
  const FitResult r = fit_brdf(table, FitOptions{}, [&](const FitProgress& p) {
    ++calls;
    saw_em = saw_em || p.stage == "em";
    CHECK(p.fraction >= 0.0);
    CHECK(p.fraction <= 1.0);
    return true;
  });
  CHECK(calls > 3);
  CHECK(saw_em);
  CHECK(r.diagnostics.inner_iterations > 0);
  CHECK(r.diagnostics.objective_trace.size() == static_cast<std::size_t>(r.diagnostics.inner_iterations));
  CHECK(r.diagnostics.timings_seconds.count("em") == 1);
  CHECK_THROWS_AS(fit_brdf(table, FitOptions{}, [](const FitProgress& p) { return p.stage != "em"; }),
                  Cancelled);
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
