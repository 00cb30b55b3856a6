// The fit pipeline's stages (core/fit/fitter.cpp): sample preparation, the isotropy decision,
// the one selection rule, the decisions rendered as prose, profile auto's candidates and the
// progress stages of the GGX refinement and the noise refit.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <initializer_list>
#include <set>
#include <string>
#include <vector>

#include "fit/amplitude_stage.h"
#include "fit/candidate_selection.h"
#include "fit/density_binning.h"
#include "fit/fit_completion.h"
#include "fit/fit_state.h"
#include "fit/fit_reasons.h"
#include "fit/fitter.h"
#include "fit/lobe_orientation.h"
#include "fit/sample_preparation.h"
#include "model/fitted_brdf.h"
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

/// The prose of a decision of every kind in `kinds`, rendered by `render`.
template <class Decision, class Render>
void render_all(std::initializer_list<typename Decision::Kind> kinds, Render render, std::set<std::string>& texts) {
  for (auto kind : kinds) {
    Decision d;
    d.kind = kind;
    texts.insert(render(d));
  }
}

TEST_CASE("stages: every decision kind renders its own prose", "[fit][stages]") {
  using P = ProfileDecision::Kind;
  using T = TailDecision::Kind;
  using A = AmplitudeDecision::Kind;
  std::set<std::string> texts;
  render_all<ProfileDecision>({P::requested_student_t, P::requested_mixture, P::mixture_no_signal, P::closed_no_signal,
                               P::closed_adequate, P::closed_over_mixture, P::mixture_over_closed},
                              profile_reason, texts);
  render_all<TailDecision>({T::requested_free, T::per_channel_lobes, T::schlick_grid, T::no_lobe, T::linear_rise,
                            T::screened_out, T::no_admissible, T::compared},
                           tail_reason, texts);
  render_all<AmplitudeDecision>(
      {A::schlick_grid, A::free_per_channel, A::schlick_rise, A::shared_rise, A::free_over_shared},
      amplitude_reason, texts);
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

namespace {

/// An elliptical mixture lobe whose profile drops to a fifth half-way out: a step no Student-t
/// follows, so profile auto tries the mixture and keeps it (the closed form misses the samples
/// by 0.16 relative RMS, the mixture by 0.13), after the closed form's GGX refinement was kept
/// and its noise-weighted refit tried.
FitParameters step_profile_model() {
  FitParameters p;
  p.rho_d = {0.0206, 0.0202, 0.0200};
  p.fresnel_r0 = {0.94, 0.63, 0.53};
  p.fresnel_rise = {0.073, 0.366, 0.475};
  p.fresnel_exponent = kSchlickRiseExponent;
  DensityParameters lobe;
  lobe.form = DensityForm::elliptical;
  lobe.profile = ProfileShape::mixture;
  lobe.rho_s = 18.5;
  lobe.alpha_x = 0.3457;
  lobe.alpha_y = 0.05096;
  lobe.phi0 = 3.14135;
  std::vector<double> weights(16, 0.1 / 0.96);
  for (int k = 8; k < 16; ++k) weights[k] = 0.02 / 0.96;
  lobe.u = {weights, -0.876402, 0.102541, 0.0};
  lobe.v = {{1.0}, -0.5, 1.0, 1.0};
  p.lobes = {lobe};
  return p;
}

}  // namespace

TEST_CASE("stages: under profile auto a kept mixture reports no closed-form tail or noise refit", "[fit][stages]") {
  // Before the tail decision and the noise estimate were the candidate's, a kept mixture
  // reported the discarded closed form's GGX refinement ("GGX (nu = 1): ...; refitted with each
  // sample's weight over its noise variance") and its noise estimate.
  const BrdfTable table = test::noisy_utia_without_grazing(FittedBrdf(step_profile_model()), 5);
  const FitResult with_auto = fit_brdf(table, FitOptions{});
  const FitDiagnostics& d = with_auto.diagnostics;
  REQUIRE(d.decisions.profile.kind == ProfileDecision::Kind::mixture_over_closed);
  // The discarded closed form was refined as GGX (and its noise-weighted refit tried).
  REQUIRE(d.decisions.profile.closed_nu == 1.0);
  FitOptions mixture;
  mixture.profile = ProfileMode::mixture;
  const FitResult with_mixture = fit_brdf(table, mixture);
  REQUIRE(with_mixture.diagnostics.status != FitStatus::failed);
  CHECK(d.decisions.tail.kind == TailDecision::Kind::none);
  CHECK(d.decisions.tail.noise.kind == NoiseRefitDecision::Kind::not_tried);
  CHECK(d.tail_reason.empty());
  CHECK(d.tail_reason == with_mixture.diagnostics.tail_reason);
  CHECK_FALSE(d.noise.estimated);
  CHECK_FALSE(d.noise.weighted);
  CHECK(d.noise.additive_sigma == 0.0);
  CHECK(d.amplitude_reason == with_mixture.diagnostics.amplitude_reason);
  CHECK(with_auto.parameters.lobes[0].profile == ProfileShape::mixture);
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

namespace {

/// A FitState on the samples of a known model, with that model as the candidate and its lobe.
struct KnownModel {
  FitParameters truth;
  BrdfTable table;
  FitOptions options;
  FitState state;

  static FitParameters ggx_model() {
    FitParameters p;
    p.rho_d = {0.2, 0.15, 0.1};
    p.fresnel_r0 = {0.05, 0.06, 0.07};
    p.fresnel_rise = {0.3, 0.2, 0.1};
    p.fresnel_exponent = kSchlickRiseExponent;
    const DensityParameters lobe = ggx_lobe(0.2, 0.2, 0.0);
    p.lobes = {lobe};
    return p;
  }

  KnownModel()
      : truth(ggx_model()),
        table(sample_table(FittedBrdf(truth), SynthGrid::utia())),
        state(table, options, ProgressCallback{}) {
    PreparedSamples prepared = prepare_samples(table);
    state.samples = std::move(prepared.samples);
    state.model = state.fresh_candidate(truth);
    state.model.lobes[0].lobe.emplace(truth.lobes[0]);
  }
};

}  // namespace

TEST_CASE("stages: the amplitude stage recovers a known amplitude with the true lobe", "[fit][stages]") {
  KnownModel known;
  FitParameters& params = known.state.model.params;
  params.fresnel_r0 = {0.5, 0.5, 0.5};  // a wrong start; rho_d stays the truth's (mixture path)
  params.fresnel_rise = {0.0, 0.0, 0.0};
  const std::vector<double> k = fit_amplitude_stage(known.state, false);
  REQUIRE(k.size() == known.state.samples.size());
  for (int c = 0; c < 3; ++c) {
    CHECK(params.fresnel_r0[c] == Approx(known.truth.fresnel_r0[c]).epsilon(1e-6));
    CHECK(params.fresnel_rise[c] == Approx(known.truth.fresnel_rise[c]).epsilon(1e-5));
  }
  CHECK(known.state.model.amplitude.kind == AmplitudeDecision::Kind::free_per_channel);
  CHECK(known.state.model.amplitude.rise == RiseExponentChoice::mixture_schlick);
}

TEST_CASE("stages: with the true model the density estimate of every sample is the true p(h)", "[fit][stages]") {
  KnownModel known;
  const Lobe lobe(known.truth.lobes[0]);
  double worst = 0.0;
  for (const PreparedSample& s : known.state.samples) {
    const double p = lobe.density().evaluate(s.h);
    if (!(p > 1e-3)) continue;
    worst = std::max(worst, std::abs(known.state.density_estimate(s, 0) / p - 1.0));
  }
  // The table's g (interpolated) against the closed form's: a few 1e-4 at most.
  CHECK(worst < 1e-3);
}

TEST_CASE("stages: completion flags an amplitude above the physical bound once", "[fit][stages]") {
  FitParameters params = KnownModel::ggx_model();
  FitDiagnostics diag;
  check_amplitude_bound(params, diag);
  CHECK_FALSE(diag.amplitude_exceeds_bound);
  params.fresnel_r0[1] = 0.9;
  params.fresnel_rise[1] = 0.2;  // F(grazing) = 1.1
  check_amplitude_bound(params, diag);
  check_amplitude_bound(params, diag);
  CHECK(diag.amplitude_exceeds_bound);
  CHECK(diag.notes.size() == 1);
}

namespace {

/// The first binning and the orientation stage of a fit of `table` under `options`.
FitState oriented(const BrdfTable& table, const FitOptions& options) {
  FitState state(table, options, ProgressCallback{});
  PreparedSamples prepared = prepare_samples(table);
  state.samples = std::move(prepared.samples);
  state.incidence_azimuths = std::move(prepared.incidence_azimuths);
  FitParameters start;
  start.rho_d = {0.25, 0.22, 0.35};
  start.set_schlick({0.05, 0.05, 0.05});
  state.model = state.fresh_candidate(start);
  state.grid = make_rotated_grid(DensityForm::slope_space, state.opt.theta_bins, state.opt.phi_bins, 0.0);
  place_samples(state.grid, state.samples);
  orient_lobe(state, bin_distributions(state));
  return state;
}

}  // namespace

TEST_CASE("stages: the orientation finds an anisotropic lobe's axes and decides by the data", "[fit][stages]") {
  const BrdfTable table = test::utia_without_grazing(AnisotropicWard(test::satin()));
  const FitState state = oriented(table, FitOptions{});
  REQUIRE(state.rotated);
  REQUIRE(state.isotropy.has_value());
  CHECK(state.isotropy->kind == IsotropyDecision::Kind::anisotropic_by_data);
  CHECK_FALSE(state.diag.isotropic);
  CHECK(state.grid.form == DensityForm::elliptical);
  // The truth: alpha (0.30, 0.12) with the tangent at 30 degrees.
  CHECK(state.isotropy->axis_ratio > 1.8);
  const double turn = std::remainder(state.grid.phi0 - degrees_to_radians(30.0), kHalfPi);
  CHECK(std::abs(turn) < degrees_to_radians(3.0));
  // The samples moved to the new grid.
  const auto misplaced = std::count_if(state.samples.begin(), state.samples.end(),
                                       [&](const PreparedSample& s) { return s.cell != state.grid.locate(s.h); });
  CHECK(misplaced == 0);

  FitOptions circle;
  circle.isotropy = Isotropy::isotropic;
  const FitState round = oriented(table, circle);
  CHECK(round.isotropy->kind == IsotropyDecision::Kind::requested_isotropic);
  CHECK(round.diag.isotropic);
  CHECK(round.grid.alpha_x == round.grid.alpha_y);
}
