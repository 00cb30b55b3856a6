// The axes of the elliptical density form (fit_options.h, DensityForm::elliptical): the
// rotation phi0 and the slope scales alpha_x, alpha_y whose ellipses
// s = (x / alpha_x)^2 + (y / alpha_y)^2 are the level sets of the measured lobe.
//
// Input: estimates of p(h) at the half vectors of observed samples. For a given ellipse every
// estimate, times cos^4 theta_h (the facet mass per unit slope area), should be a function of s
// alone (model/microfacet_density.h). The shape (alpha_x / alpha_y and phi0) is chosen to
// minimise the variance left unexplained by that function: the estimates (square-rooted, which
// weighs peak and tail alike as a Poisson deviance would) are binned over t, and their residual
// about the piecewise-linear interpolation of the bin means is compared with their variance. The overall scale does not change the level sets; it is
// set so that the profile falls to half its peak at s = sqrt(2) - 1, where a GGX lobe of
// roughness alpha does (a Beckmann lobe at s = log 2), so that a GGX-like lobe has a nearly flat
// profile u over zeta and every lobe's core and tail fall on well-resolved cells.
#pragma once

#include <vector>

#include "math/conventions.h"
#include "math/equal_directions.h"

namespace brdfmap {

/// Result of estimate_lobe_axes.
struct LobeAxes {
  double phi0 = 0.0;     ///< rotation of the x axis from the tangent (radians)
  double alpha_x = 0.1;  ///< slope scale along x
  double alpha_y = 0.1;  ///< slope scale along y
  /// Fraction of the estimates' variance a function of t leaves unexplained, for the best
  /// isotropic ellipse (a circle) and for the best anisotropic one (<= the isotropic value).
  double unexplained_isotropic = 1.0;
  double unexplained_anisotropic = 1.0;
  /// The best circle's scale (alpha_x = alpha_y of the isotropic fit, found first): a caller
  /// that decides for a circle takes circle_of() instead of searching again.
  double isotropic_alpha = 0.1;
};

/// What estimate_lobe_axes returns for the same estimates with `anisotropic` false: the circle
/// of `axes` (phi0 0, both scales isotropic_alpha, both fractions unexplained_isotropic).
LobeAxes circle_of(const LobeAxes& axes);

/// Estimates the axes from density estimates `p` at unit half vectors `h` (same length; negative
/// estimates count as 0). `phi0_guess` starts the rotation search (e.g. the principal axis of the
/// binned distribution). With `anisotropic` false only a circle is fitted (alpha_x == alpha_y,
/// phi0 = 0) and unexplained_anisotropic equals unexplained_isotropic. Throws InvalidArgument for
/// inputs of different lengths; returns the defaults when fewer than 8 usable estimates exist.
/// `groups`, when given, is group_equal_directions(h) (the fit's, found once): else h is grouped
/// here.
LobeAxes estimate_lobe_axes(const std::vector<Vec3>& h, const std::vector<double>& p,
                            double phi0_guess, bool anisotropic, const DirectionGroups* groups = nullptr);

}  // namespace brdfmap
