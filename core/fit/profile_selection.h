// Stage 7 of the fit (fitter.cpp): the profile. The mixture or the closed form as requested,
// or under profile auto the closed form first (with its GGX refinement) and the mixture only
// when the closed form misses the observed samples by more than kClosedFormAdequate; the two
// are then candidates, and the mixture replaces the closed form only when its observed error
// is clearly lower (kProfileTolerance, candidate_selection.h), and then finishes its budget.
#pragma once

#include <optional>
#include <string>

#include "fit/fit_quality.h"
#include "fit/fit_state.h"

namespace brdfmap {

/// The kept candidate's observed-sample quality, when the selection measured it.
struct ProfileOutcome {
  std::optional<std::string> failure;  ///< why the fit failed
  std::optional<FitQuality> quality;
};

/// Fits the profile(s) the options ask for into FitState::model, starting from its rho_d and
/// first amplitude; sets diag.profile_reason (elliptical form) and diag.tail_reason.
ProfileOutcome fit_profile(FitState& state);

}  // namespace brdfmap
