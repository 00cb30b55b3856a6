// Stage 2 of the fit (fitter.cpp): the lobe's axes and, for the elliptical form, its
// isotropy, found once from the density estimates of the first binning; the grid of d then
// moves to the axes (a rotated 2-D grid, or the elliptical form's grid over zeta).
#pragma once

#include <vector>

#include "fit/fit_decisions.h"
#include "fit/fit_state.h"
#include "fit/lobe_axes.h"

namespace brdfmap {

/// Principal axis of the core of d in unrotated slope space (cells above 5% of the peak).
double principal_axis(const ObservedDistribution& d);

/// The isotropy decision under the options from the estimated axes (`one_azimuth`: every
/// sample has the same phi_i; `by_construction`: the table is isotropic by its layout or
/// declared so, and isotropy is auto).
IsotropyDecision decide_isotropy(Isotropy isotropy, const LobeAxes& axes, bool by_construction,
                                 bool one_azimuth);

/// Finds the axes from `distributions` (the first binning of every lobe), decides isotropy
/// (elliptical form: FitState::isotropy, diag.isotropic), sets the grid and places the samples
/// on it. Sets FitState::rotated.
void orient_lobe(FitState& state, const std::vector<ObservedDistribution>& distributions);

}  // namespace brdfmap
