#include "fit/noise_refit_stage.h"

#include "fit/candidate_selection.h"
#include "fit/ggx_stage.h"
#include "fit/noise_model.h"

namespace brdfmap {

NoiseRefitDecision refit_with_noise_weights(FitState& state, const FitParameters& base, const GgxRefinement& ggx,
                                     const GgxRefinementSettings& settings) {
  FitCandidate& model = state.model;
  const NoiseEstimate noise = estimate_noise(state.samples, state.values.of(model.params, state.samples, &state.directions));
  NoiseRefitDecision decision;
  if (!noise.noise.valid) return decision;
  state.report("noise_refit", model.outer_iterations, 0, ggx.error, 1.0);
  GgxRefinementSettings weighted_settings = settings;
  weighted_settings.screen_error = std::numeric_limits<double>::infinity();
  GgxRefinementStart near;
  near.alpha_x = ggx.alpha_x;
  near.alpha_y = ggx.alpha_y;
  near.phi0 = ggx.phi0;
  near.ratio = ggx.ratio;
  const GgxRefinement weighted = refine_ggx(state.samples, near, weighted_settings, noise.weights, &state.directions);
  NoiseDiagnostics& estimated = model.noise;
  estimated.additive_sigma = noise.noise.additive_sigma;
  estimated.relative_sigma = noise.noise.relative_sigma;
  estimated.estimated = true;
  // Kept when it still reproduces the samples by the metric's own weight within
  // kGgxTolerance of the unweighted fit: noise costs it a fraction of that, a
  // systematic misfit the variance model mistook for noise more.
  decision.additive_sigma = noise.noise.additive_sigma;
  decision.relative_sigma = noise.noise.relative_sigma;
  decision.kind = NoiseRefitDecision::Kind::no_admissible;
  if (!weighted.valid) return decision;
  const FitParameters refitted = with_ggx_lobe(base, weighted, settings.isotropic);
  decision.refitted_error = state.weighted_error(refitted);
  decision.unweighted_error = ggx.error;
  decision.tolerance = kGgxTolerance;
  if (keeps_preferred(decision.refitted_error, ggx.error, kGgxTolerance)) {
    model.params = refitted;
    estimated.weighted = true;
    model.last_change = weighted.last_change;
    model.converged = weighted.last_change < state.opt.tolerance;
    decision.kind = NoiseRefitDecision::Kind::refitted;
  } else {
    decision.kind = NoiseRefitDecision::Kind::kept_unweighted;
  }
  return decision;
}

}  // namespace brdfmap
