#include "fit/profile_selection.h"

#include <algorithm>
#include <sstream>

#include "fit/candidate_selection.h"
#include "fit/closed_form_shape.h"
#include "fit/ggx_stage.h"
#include "fit/mixture_shape.h"
#include "fit/outer_loop.h"
#include "model/fitted_brdf.h"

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
  return assess_fit_quality(state.table, FittedBrdf(state.model.params));
}

/// Profile auto once the closed form missed the samples: the mixture from the start (its own
/// rho_d and amplitude; the axes and isotropy kept), for kAutoMixtureIterations, compared with
/// the closed-form candidate, then for the rest of its budget only if it is kept.
ProfileOutcome closed_form_or_mixture(FitState& state, const FitParameters& start_params,
                                      const std::optional<FitQuality>& closed_quality,
                                      const std::optional<std::string>& closed_failure, std::ostringstream& why) {
  const int max_outer = state.opt.max_outer_iterations;
  FitCandidate closed = std::move(state.model);
  state.model = state.fresh_candidate(start_params);
  state.pass_start = 0.6;
  state.pass_span = 0.3;
  const int mixture_budget = std::min(kAutoMixtureIterations, max_outer);
  MixtureShape mixture(false);
  if (auto failure = run_outer_loop(state, mixture, mixture_budget)) return {failure, std::nullopt};
  const FitQuality mixture_quality = observed_quality(state);
  state.pass_start = 0.9;
  state.pass_span = 0.1;
  if (closed_quality && keeps_preferred(closed_quality->rel_rms_cos, mixture_quality.rel_rms_cos, kProfileTolerance)) {
    why << "student-t (beta " << closed.params.lobes[0].profile_beta << ", nu " << closed.params.lobes[0].profile_nu
        << "): observed relative RMS " << closed_quality->rel_rms_cos << " against the mixture's "
        << mixture_quality.rel_rms_cos << " (the closed form is kept unless the mixture is more than "
        << 100.0 * kProfileTolerance << "% better)";
    state.model = std::move(closed);
    return {std::nullopt, closed_quality};
  }
  FitQuality chosen = mixture_quality;
  if (!state.model.converged && mixture_budget < max_outer) {
    // The rest of the mixture's budget, from its own state.
    MixtureShape warm(true);
    if (auto failure = run_outer_loop(state, warm, max_outer - mixture_budget)) return {failure, std::nullopt};
    chosen = observed_quality(state);
  }
  why << "mixture: observed relative RMS " << chosen.rel_rms_cos;
  if (chosen.rel_rms_cos != mixture_quality.rel_rms_cos) {
    why << " (after " << mixture_budget << " outer iterations " << mixture_quality.rel_rms_cos << ")";
  }
  if (closed_quality) {
    why << " against the closed form's " << closed_quality->rel_rms_cos;
  } else {
    why << " (the closed form failed: " << *closed_failure << ")";
  }
  return {std::nullopt, chosen};
}

}  // namespace

ProfileOutcome fit_profile(FitState& state) {
  const FitOptions& opt = state.opt;
  const bool try_closed = state.elliptical && opt.profile != ProfileMode::mixture;
  const bool try_mixture = !state.elliptical || opt.profile != ProfileMode::student_t;
  FitDiagnostics& diag = state.diag;
  if (try_closed && !try_mixture) {
    ClosedFormShape closed;
    if (auto failure = run_outer_loop(state, closed, opt.max_outer_iterations)) return {failure, std::nullopt};
    refine_as_ggx(state);
    diag.profile_reason = "student-t: requested";
    return {};
  }
  if (!try_closed) {
    MixtureShape mixture(false);
    if (auto failure = run_outer_loop(state, mixture, opt.max_outer_iterations)) return {failure, std::nullopt};
    if (state.elliptical) {
      diag.profile_reason = has_signal(state.model.params) ? "mixture: requested" : "mixture: no specular signal";
    }
    return {};
  }
  const FitParameters start_params = state.model.params;  // rho_d from the separation, the first amplitude
  state.pass_span = 0.6;
  ClosedFormShape closed;
  const std::optional<std::string> closed_failure = run_outer_loop(state, closed, opt.max_outer_iterations);
  if (!closed_failure) refine_as_ggx(state);
  const FitClock::time_point t = FitClock::now();
  std::optional<FitQuality> closed_quality;
  if (!closed_failure) closed_quality = observed_quality(state);
  const bool signal = !closed_failure && has_signal(state.model.params);
  std::ostringstream why;
  ProfileOutcome outcome;
  if (closed_quality && !signal) {
    why << "student-t: no specular signal";
    outcome.quality = closed_quality;
  } else if (closed_quality && closed_quality->rel_rms_cos <= kClosedFormAdequate) {
    const DensityParameters& lobe = state.model.params.lobes[0];
    why << "student-t (beta " << lobe.profile_beta << ", nu " << lobe.profile_nu << "): observed relative RMS "
        << closed_quality->rel_rms_cos << " (within " << kClosedFormAdequate << ", the mixture was not tried)";
    outcome.quality = closed_quality;
  } else {
    outcome = closed_form_or_mixture(state, start_params, closed_quality, closed_failure, why);
    if (outcome.failure) return outcome;
  }
  diag.profile_reason = why.str();
  diag.timings_seconds["profile"] = seconds_since(t);
  return outcome;
}

}  // namespace brdfmap
