// The binning step of the outer loop (fitter.cpp): each sample's density estimate p(h), from
// the specular residual with the current <h.n>, g and F, binned onto the grid of d
// (observed_distribution.h), its interior gaps closed.
#pragma once

#include <vector>

#include "fit/fit_state.h"

namespace brdfmap {

/// d of every lobe with the current model. The first time a 2-D form's d shows a peak at most
/// 2 cells wide, a note says the lobe is at the grid's resolution limit.
std::vector<ObservedDistribution> bin_distributions(FitState& state);

}  // namespace brdfmap
