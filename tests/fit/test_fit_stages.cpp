// The fit pipeline's stages (core/fit/fitter.cpp): sample preparation, the isotropy decision,
// the one selection rule, the decisions rendered as prose, profile auto's candidates and the
// progress stages of the GGX refinement and the noise refit.
#include <catch2/catch.hpp>

#include <cmath>
#include <set>
#include <string>
#include <vector>

#include "fit/candidate_selection.h"
#include "fit/fit_reasons.h"
#include "fit/fitter.h"
#include "fit/lobe_orientation.h"
#include "fit/sample_preparation.h"
#include "synth/analytic_brdfs.h"
#include "synth/sample_table.h"
#include "fit_test_support.h"

using namespace brdfmap;

namespace {

/// The suite's satin on a goniometer layout (theta_i 0, 20, 40, 60 at one phi_i).
BrdfTable goniometer_satin() {
  return sample_table(AnisotropicWard(test::satin()), SynthGrid::instrument({0, 20, 40, 60}, {180}, 1, 10, 75));
}

}  // namespace

TEST_CASE("stages: sample preparation skips missing, non-finite and horizon samples", "[fit][stages]") {
  BrdfTable table;
  auto sample = [](double theta_i, double theta_o, double value) {
    BrdfSample s;
    s.theta_i = theta_i;
    s.phi_i = 0.0;
    s.theta_o = theta_o;
    s.phi_o = kPi;
    s.value = {value, value, value};
    return s;
  };
  table.samples = {sample(0.3, 0.4, 1.0), sample(0.0, 0.2, 2.0), sample(kPi / 2, 0.2, 1.0),
                   sample(0.2, 0.2, std::nan(""))};
  table.samples.push_back(sample(0.1, 0.1, 1.0));
  table.samples.back().missing = true;
  const PreparedSamples prepared = prepare_samples(table);
  REQUIRE(prepared.samples.size() == 2);
  CHECK(prepared.samples[0].value[0] == 1.0);
  CHECK(prepared.samples[0].weight == Approx(std::cos(0.3) * std::cos(0.3)));
  CHECK(prepared.samples[0].h.z > 0.99 * std::cos(0.05));
  // theta_i = 0 has no incidence azimuth.
  CHECK(prepared.incidence_azimuths.size() == 1);
}

TEST_CASE("stages: the selection rule keeps the preferred candidate within its tolerance", "[fit][stages]") {
  CHECK(keeps_preferred(1.0, 1.0, 0.0));
  CHECK(keeps_preferred(1.02, 1.0, 0.02));
  CHECK_FALSE(keeps_preferred(1.03, 1.0, 0.02));
  CHECK(keeps_preferred(0.5, 1.0, 0.0));
  CHECK_FALSE(keeps_preferred(std::nan(""), 1.0, 0.1));
}

TEST_CASE("stages: the isotropy decision is an enum the options and the axes decide", "[fit][stages]") {
  using Kind = IsotropyDecision::Kind;
  LobeAxes ellipse;
  ellipse.alpha_x = 0.3;
  ellipse.alpha_y = 0.1;
  ellipse.unexplained_anisotropic = 0.01;
  ellipse.unexplained_isotropic = 0.1;
  CHECK(decide_isotropy(Isotropy::automatic, ellipse, false, false).kind == Kind::anisotropic_by_data);
  CHECK(decide_isotropy(Isotropy::automatic, ellipse, true, false).kind == Kind::isotropic_by_table);
  CHECK(decide_isotropy(Isotropy::isotropic, ellipse, false, false).kind == Kind::requested_isotropic);
  CHECK(decide_isotropy(Isotropy::anisotropic, ellipse, false, false).kind == Kind::requested_anisotropic);
  LobeAxes round = ellipse;
  round.alpha_y = 0.29;  // ratio below 1.1
  const IsotropyDecision d = decide_isotropy(Isotropy::automatic, round, false, true);
  CHECK(d.kind == Kind::isotropic_by_data);
  CHECK(d.isotropic());
  CHECK(d.axis_ratio == Approx(0.3 / 0.29));
  // The prose is rendered from the decision, not the other way round.
  CHECK(isotropy_reason(d, DensityForm::elliptical).rfind("isotropic: the best ellipse", 0) == 0);
  CHECK(isotropy_reason(d, DensityForm::elliptical).find("(one phi_i") != std::string::npos);
  CHECK(isotropy_reason(std::nullopt, DensityForm::separable).rfind("not decided", 0) == 0);
}

TEST_CASE("stages: every decision kind renders its own prose", "[fit][stages]") {
  std::set<std::string> texts;
  for (auto kind : {ProfileDecision::Kind::requested_student_t, ProfileDecision::Kind::requested_mixture,
                    ProfileDecision::Kind::mixture_no_signal, ProfileDecision::Kind::closed_no_signal,
                    ProfileDecision::Kind::closed_adequate, ProfileDecision::Kind::closed_over_mixture,
                    ProfileDecision::Kind::mixture_over_closed}) {
    ProfileDecision d;
    d.kind = kind;
    texts.insert(profile_reason(d));
  }
  for (auto kind : {TailDecision::Kind::requested_free, TailDecision::Kind::per_channel_lobes,
                    TailDecision::Kind::schlick_grid, TailDecision::Kind::no_lobe, TailDecision::Kind::linear_rise,
                    TailDecision::Kind::screened_out, TailDecision::Kind::no_admissible,
                    TailDecision::Kind::compared}) {
    TailDecision d;
    d.kind = kind;
    texts.insert(tail_reason(d));
  }
  for (auto kind : {AmplitudeDecision::Kind::schlick_grid, AmplitudeDecision::Kind::free_per_channel,
                    AmplitudeDecision::Kind::schlick_rise, AmplitudeDecision::Kind::shared_rise,
                    AmplitudeDecision::Kind::free_over_shared}) {
    AmplitudeDecision d;
    d.kind = kind;
    texts.insert(amplitude_reason(d));
  }
  CHECK(texts.size() == 7 + 8 + 5);
  CHECK(texts.count("") == 0);
  CHECK(profile_reason(ProfileDecision{}).empty());
  CHECK(tail_reason(TailDecision{}).empty());
}

TEST_CASE("stages: under profile auto a kept closed form keeps its own amplitude decision", "[fit][stages]") {
  // Before the candidates, the closed form's parameters were restored after the mixture was
  // tried, but the amplitude's reason stayed the discarded mixture's ("only the closed-form
  // profile tries the linear rise" for a closed-form result).
  const BrdfTable table = goniometer_satin();
  FitOptions automatic;
  automatic.isotropy = Isotropy::isotropic;
  const FitResult with_auto = fit_brdf(table, automatic);
  REQUIRE(with_auto.diagnostics.decisions.profile.kind == ProfileDecision::Kind::closed_over_mixture);
  FitOptions closed = automatic;
  closed.profile = ProfileMode::student_t;
  const FitResult with_closed = fit_brdf(table, closed);
  REQUIRE(with_closed.diagnostics.status != FitStatus::failed);
  // The same closed-form candidate: the same parameters, decisions and reasons.
  CHECK(with_auto.parameters.lobes[0].alpha_x == with_closed.parameters.lobes[0].alpha_x);
  CHECK(with_auto.parameters.rho_d == with_closed.parameters.rho_d);
  CHECK(with_auto.parameters.fresnel_rise == with_closed.parameters.fresnel_rise);
  CHECK(with_auto.diagnostics.decisions.amplitude.kind == with_closed.diagnostics.decisions.amplitude.kind);
  CHECK(with_auto.diagnostics.decisions.amplitude.rise != RiseExponentChoice::mixture_schlick);
  CHECK(with_auto.diagnostics.amplitude_reason == with_closed.diagnostics.amplitude_reason);
  CHECK(with_auto.diagnostics.tail_reason == with_closed.diagnostics.tail_reason);
  CHECK(with_auto.diagnostics.outer_iterations == with_closed.diagnostics.outer_iterations);
}

TEST_CASE("stages: the progress reports the GGX refinement and the noise refit, never going back",
          "[fit][stages]") {
  const BrdfTable table = test::noisy_utia_without_grazing(AnisotropicGgx(test::plastic()), 7);
  std::vector<std::string> stages;
  double last_fraction = 0.0;
  bool monotone = true;
  const FitResult r = fit_brdf(table, FitOptions{}, [&](const FitProgress& p) {
    if (stages.empty() || stages.back() != p.stage) stages.push_back(p.stage);
    monotone = monotone && p.fraction >= last_fraction;
    last_fraction = p.fraction;
    return true;
  });
  REQUIRE(r.diagnostics.decisions.tail.kind == TailDecision::Kind::compared);
  REQUIRE(r.diagnostics.decisions.tail.ggx_kept);
  REQUIRE(r.diagnostics.noise.estimated);
  const std::set<std::string> seen(stages.begin(), stages.end());
  CHECK(seen.count("ggx_refinement") == 1);
  CHECK(seen.count("noise_refit") == 1);
  CHECK(stages.front() == "diffuse");
  CHECK(stages.back() == "done");
  CHECK(monotone);
}
