// Step 4 of the fit pipeline (fitter.cpp), after a kept GGX refinement: a kept GGX refinement refitted with each sample's weight
// divided by its noise variance, estimated from the fit's residuals (noise_model.h,
// docs/method.md 2.5.3), and kept when it still reproduces the samples by the metric's own
// weight within kGgxTolerance of the unweighted fit.
#pragma once


#include "fit/fit_decisions.h"
#include "fit/fit_state.h"
#include "fit/ggx_refinement.h"

namespace brdfmap {

/// `base`: the model before the refinement; `ggx`: the kept refinement with its `settings`.
/// Replaces the candidate with the refit when it is kept, records the noise estimate in the candidate (FitCandidate::noise); returns the decision.
NoiseRefitDecision refit_with_noise_weights(FitState& state, const FitParameters& base, const GgxRefinement& ggx,
                                     const GgxRefinementSettings& settings);

}  // namespace brdfmap
