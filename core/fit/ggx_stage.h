// Step 4 of the fit pipeline (fitter.cpp): under tail index auto or ggx, the closed form's lobe refined
// as GGX (nu = 1) on the samples with rho_d and the amplitude (ggx_refinement.h), and kept
// unless the free tail fits clearly better (kGgxTolerance, candidate_selection.h); when it is
// kept, the noise-weighted refit (noise_refit_stage.h) follows.
#pragma once

#include "fit/fit_state.h"
#include "fit/ggx_refinement.h"

namespace brdfmap {

/// The model `base` with the lobe, rho_d and amplitude of a GGX refinement (beta 1, nu 1); an
/// isotropic lobe keeps `base`'s angle (it has none that matters).
FitParameters with_ggx_lobe(const FitParameters& base, const GgxRefinement& refined, bool isotropic);

/// Refines the candidate's closed-form lobe as GGX and replaces the candidate with it when it is
/// kept; records the candidate's TailDecision (FitCandidate::tail).
void refine_as_ggx(FitState& state);

}  // namespace brdfmap
