// The semi-parametric profile fitted by the log ratio (issue: real measurements; docs/fitting.md
// "Robust log-ratio stage"). One GGX lobe draws the peak of few real surfaces: a paint's peak
// measured through an instrument's aperture is flat on top and falls off faster than GGX's
// (1 + s)^-2 tail, and the log ratio sees every sample of it. This fit keeps the GGX
// candidate's elliptical scale alpha (a_x = a_y: rotation invariant about the normal) and frees
// the radial profile u(zeta) of the elliptical density (model/microfacet_density.h): a
// constrained Gaussian mixture of `components` Gaussians of one spacing over zeta in (-1, 1),
// mirror-symmetric (component k and K + 1 - k share a weight, so u is even in zeta as the
// density requires), weights summing to 1 (the paper's mixture, fitted here by the log ratio,
// not by EM on a binned density).
//
// The lobe is K = p(h) <h.n> / (4 g(k1) g(k2)) (model/lobe.h); p is linear in the weights,
// <h.n> / (4 g g) depends on them through the normalisers. The fit alternates, as the paper's
// does between the density and the shadowing: the normalisers of the current weights held
// fixed, the weights (by their softmax logits), the body and the bounded amplitude are fitted
// by robust Levenberg-Marquardt on the log ratio; then the normalisers are recomputed from the
// new density. The body, the amplitude bounds, the rho_d floor and the loss are
// LogRatioSettings' (log_ratio_fit.h).
#pragma once

#include <cstddef>
#include <vector>

#include "fit/log_ratio_fit.h"
#include "fit/prepared_sample.h"

namespace brdfmap {

struct ProfileFitSettings {
  int components = 16;   ///< K, even (pairs of mirrored components share a weight)
  int rounds = 3;        ///< normaliser updates (each followed by a Levenberg-Marquardt fit)
  int max_iterations = 40;  ///< per round
};

/// Fits the profile, body and amplitude to `samples` (indices `use`; all when empty) from
/// `start`, a GGX model of log_ratio_fit.h (its alpha is the elliptical scale, kept; its body,
/// rho_d and amplitude are the start). The result's `model.lobes` holds the fitted density
/// (elliptical, profile mixture, alpha_x = alpha_y = start.alpha); model.to_parameters() is the
/// fitted BRDF. `valid` false when no finite model was found.
LogRatioFit fit_log_ratio_profile(const std::vector<PreparedSample>& samples, const std::vector<std::size_t>& use,
                                  const LogRatioModel& start, const LogRatioSettings& settings,
                                  const ProfileFitSettings& profile = {});

/// The elliptical density of scale alpha with the mirror-symmetric mixture profile of
/// `pair_weights` (pair p = components p and K - 1 - p, 0-based; weights summing to 1).
DensityParameters symmetric_profile_lobe(double alpha, const std::vector<double>& pair_weights);

}  // namespace brdfmap
