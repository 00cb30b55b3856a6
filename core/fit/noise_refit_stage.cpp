#include "fit/noise_refit_stage.h"

#include <sstream>

#include "fit/candidate_selection.h"
#include "fit/ggx_stage.h"
#include "fit/noise_model.h"
#include "model/fitted_brdf.h"

namespace brdfmap {

std::string refit_with_noise_weights(FitState& state, const FitParameters& base, const GgxRefinement& ggx,
                                     const GgxRefinementSettings& settings) {
  FitCandidate& model = state.model;
  const NoiseEstimate noise = estimate_noise(state.samples, FittedBrdf(model.params));
  if (!noise.noise.valid) return std::string();
  state.report("noise_refit", model.outer_iterations, 0, ggx.error, 1.0);
  GgxRefinementSettings weighted_settings = settings;
  weighted_settings.screen_error = std::numeric_limits<double>::infinity();
  GgxRefinementStart near;
  near.alpha_x = ggx.alpha_x;
  near.alpha_y = ggx.alpha_y;
  near.phi0 = ggx.phi0;
  near.ratio = ggx.ratio;
  const GgxRefinement weighted = refine_ggx(state.samples, near, weighted_settings, noise.weights);
  FitDiagnostics& diag = state.diag;
  diag.noise.additive_sigma = noise.noise.additive_sigma;
  diag.noise.relative_sigma = noise.noise.relative_sigma;
  diag.noise.estimated = true;
  // Kept when it still reproduces the samples by the metric's own weight within
  // kGgxTolerance of the unweighted fit: noise costs it a fraction of that, a
  // systematic misfit the variance model mistook for noise more.
  std::string verdict = "not refitted (no admissible amplitude)";
  if (weighted.valid) {
    const FitParameters refitted = with_ggx_lobe(base, weighted, settings.isotropic);
    const double refitted_error = state.weighted_error(refitted);
    std::ostringstream said;
    if (keeps_preferred(refitted_error, ggx.error, kGgxTolerance)) {
      model.params = refitted;
      diag.noise.weighted = true;
      model.last_change = weighted.last_change;
      model.converged = weighted.last_change < state.opt.tolerance;
      said << "refitted";
    } else {
      said << "not refitted (the noise-weighted fit's weighted squared error " << refitted_error
           << " is more than " << 100.0 * kGgxTolerance << " % above the unweighted " << ggx.error << ")";
    }
    verdict = said.str();
  }
  std::ostringstream why;
  why << "; " << verdict << " with each sample's weight over its noise variance, estimated from the residuals as ("
      << noise.noise.additive_sigma << ")^2 + (" << noise.noise.relative_sigma << " f)^2";
  return why.str();
}

}  // namespace brdfmap
