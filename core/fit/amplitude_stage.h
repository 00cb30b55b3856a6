// Stage 4 of the outer loop (fitter.cpp): with the lobe's new <h.n> and g, the specular
// amplitude F_c = a_c + b_c (1 - k1.h)^n per channel (fresnel_fit.h: free or bounded, the
// paper's Schlick R_s grid, or under the closed form jointly with rho_d and tied across
// channels when that fits as well).
#pragma once

#include <vector>

#include "fit/fit_state.h"

namespace brdfmap {

/// Fits the amplitude of the candidate (and, under the closed form, rho_d) and records how
/// (FitCandidate::amplitude). `closed_form`: the lobe is the closed-form profile. Returns K of
/// every sample and lobe (sample i, lobe l at i * lobe_count + l).
std::vector<double> fit_amplitude_stage(FitState& state, bool closed_form);

}  // namespace brdfmap
