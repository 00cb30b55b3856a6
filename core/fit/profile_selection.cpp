#include "fit/profile_selection.h"

#include <algorithm>

#include "fit/candidate_selection.h"
#include "fit/closed_form_shape.h"
#include "fit/fit_quality.h"
#include "fit/ggx_stage.h"
#include "fit/mixture_shape.h"
#include "fit/outer_loop.h"
#include "model/fitted_brdf.h"
#include "model/measured_response.h"

namespace brdfmap {

namespace {

// Profile `auto`: the mixture is tried only when the closed form's observed relative RMS (cos^2
// weighted, fit_quality.h) exceeds this: the suite's bound on the observed error. Below it the
// mixture was never kept on the suite or the goniometer-like tables, and trying it costs about
// 40 % of a fit; a noisy measurement above it tries the mixture as before.
constexpr double kClosedFormAdequate = 0.05;
// Profile `auto`: outer iterations of the mixture before it is compared with the closed form.
constexpr int kAutoMixtureIterations = 2;

bool has_signal(const FitParameters& params) {
  return std::any_of(params.lobes.begin(), params.lobes.end(),
                     [](const DensityParameters& lobe) { return lobe.rho_s > 0.0; });
}

FitQuality observed_quality(const FitState& state) {
  if (state.lens.identity()) return assess_fit_quality(state.samples, state.values.of(state.model.params, state.samples, &state.directions));
  // The candidate was fitted to the corrected directions: compared with the recorded table as
  // the lens reads it.
  FitParameters read = state.model.params;
  read.response = state.lens;
  return assess_fit_quality(state.table, *as_measured(read));
}

/// Profile auto once the closed form missed the samples: the mixture from the start (its own
/// rho_d and amplitude; the axes and isotropy kept), for kAutoMixtureIterations, compared with
/// the closed-form candidate, then for the rest of its budget only if it is kept.
ProfileOutcome closed_form_or_mixture(FitState& state, const FitParameters& start_params,
                                      const std::optional<FitQuality>& closed_quality) {
  const int max_outer = state.opt.max_outer_iterations;
  ProfileDecision& decision = state.profile;
  FitCandidate closed = std::move(state.model);
  state.model = state.fresh_candidate(start_params);
  state.pass_start = 0.6;
  state.pass_span = 0.3;
  decision.mixture_budget = std::min(kAutoMixtureIterations, max_outer);
  MixtureShape mixture(false);
  if (auto failure = run_outer_loop(state, mixture, decision.mixture_budget)) return {failure, std::nullopt};
  const FitQuality mixture_quality = observed_quality(state);
  decision.mixture_rel_rms = mixture_quality.rel_rms_cos;
  decision.tolerance = kProfileTolerance;
  state.pass_start = 0.9;
  state.pass_span = 0.1;
  if (closed_quality && keeps_preferred(closed_quality->rel_rms_cos, mixture_quality.rel_rms_cos, kProfileTolerance)) {
    decision.kind = ProfileDecision::Kind::closed_over_mixture;
    state.model = std::move(closed);
    return {std::nullopt, closed_quality};
  }
  FitQuality chosen = mixture_quality;
  if (!state.model.converged && decision.mixture_budget < max_outer) {
    // The rest of the mixture's budget, from its own state.
    MixtureShape warm(true);
    if (auto failure = run_outer_loop(state, warm, max_outer - decision.mixture_budget)) return {failure, std::nullopt};
    chosen = observed_quality(state);
  }
  decision.kind = ProfileDecision::Kind::mixture_over_closed;
  decision.final_rel_rms = chosen.rel_rms_cos;
  return {std::nullopt, chosen};
}

}  // namespace

ProfileOutcome fit_profile(FitState& state) {
  using Kind = ProfileDecision::Kind;
  const FitOptions& opt = state.opt;
  const bool try_closed = state.elliptical && opt.profile != ProfileMode::mixture;
  const bool try_mixture = !state.elliptical || opt.profile != ProfileMode::student_t;
  ProfileDecision& decision = state.profile;
  if (try_closed && !try_mixture) {
    ClosedFormShape closed;
    if (auto failure = run_outer_loop(state, closed, opt.max_outer_iterations)) return {failure, std::nullopt};
    refine_as_ggx(state);
    decision.kind = Kind::requested_student_t;
    return {};
  }
  if (!try_closed) {
    MixtureShape mixture(false);
    if (auto failure = run_outer_loop(state, mixture, opt.max_outer_iterations)) return {failure, std::nullopt};
    if (state.elliptical) decision.kind = has_signal(state.model.params) ? Kind::requested_mixture : Kind::mixture_no_signal;
    return {};
  }
  const FitParameters start_params = state.model.params;  // rho_d from the separation, the first amplitude
  state.pass_span = 0.6;
  ClosedFormShape closed;
  decision.closed_failure = run_outer_loop(state, closed, opt.max_outer_iterations);
  if (!decision.closed_failure) refine_as_ggx(state);
  const FitClock::time_point t = FitClock::now();
  std::optional<FitQuality> closed_quality;
  if (!decision.closed_failure) {
    closed_quality = observed_quality(state);
    decision.closed_rel_rms = closed_quality->rel_rms_cos;
    decision.closed_beta = state.model.params.lobes[0].profile_beta;
    decision.closed_nu = state.model.params.lobes[0].profile_nu;
  }
  ProfileOutcome outcome;
  if (closed_quality && !has_signal(state.model.params)) {
    decision.kind = Kind::closed_no_signal;
    outcome.quality = closed_quality;
  } else if (closed_quality && closed_quality->rel_rms_cos <= kClosedFormAdequate) {
    decision.kind = Kind::closed_adequate;
    decision.adequate_bound = kClosedFormAdequate;
    outcome.quality = closed_quality;
  } else {
    outcome = closed_form_or_mixture(state, start_params, closed_quality);
    if (outcome.failure) return outcome;
  }
  state.diag.timings_seconds["profile"] = seconds_since(t);
  return outcome;
}

}  // namespace brdfmap
