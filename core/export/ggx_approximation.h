// An analytic stand-in for a fitted BRDF, for renderers that only know standard microfacet
// materials: anisotropic GGX with Smith masking and Schlick Fresnel plus a Lambert term
// (synth/analytic_brdfs.h, AnisotropicGgx),
//
//   f~_c(k1, k2) = rho_d_c / pi + D(h) G1(k1) G1(k2) F_c(k1.h) / (4 cos theta_i cos theta_o),
//   F_c(c) = r0_c + (1 - r0_c) (1 - c)^5,
//
// fitted by weighted least squares to the reconstruction f (the FittedBrdf), not to the
// measured samples: the reconstruction is defined over the whole hemisphere, so the stand-in
// is constrained where the measurement had holes too. The error measure is the relative RMS
//
//   rel_rms_cos = sqrt( sum w (f~ - f)^2 / sum w f^2 ),  w = cos theta_i cos theta_o dw_i dw_o,
//
// over a half/difference-angle grid of direction pairs (theta_h graded towards the pole, so a
// sharp lobe's peak is resolved; phi_d over [0, pi) because both BRDFs are reciprocal). The
// cosines weight the error as reflected radiance under uniform light.
//
// The roughnesses and the tangent rotation are found by Nelder-Mead on log alpha_x, log alpha_y
// and the rotation; for each trial the colours (rho_d_c, r0_c in [0, 1]) are linear in the
// model and solved exactly (variable projection), so the simplex moves in three dimensions only.
#pragma once

#include <cmath>
#include <functional>

#include "model/fitted_brdf.h"
#include "synth/analytic_brdfs.h"

namespace brdfmap {

/// Resolution of the direction-pair grid the approximation is fitted on.
struct ApproximationGrid {
  int theta_h = 24;  ///< graded: theta_h = (pi/2) ((i + 0.5) / n)^2
  int phi_h = 24;    ///< uniform on [0, 2 pi)
  int theta_d = 16;  ///< uniform on [0, pi/2)
  int phi_d = 12;    ///< uniform on [0, pi)
};

struct GgxApproximation {
  /// alpha_x >= alpha_y; tangent_angle in (-pi/2, pi/2]: the axis of alpha_x, from +x.
  GgxParameters ggx;
  double rel_rms_cos = 0.0;  ///< of the stand-in against the reconstruction (see above)
  bool isotropic = false;    ///< fitted with alpha_x = alpha_y (the reconstruction is isotropic)
  int objective_evaluations = 0;
};

/// Fits the stand-in to `brdf`. The start is the first lobe's axes when it is elliptical,
/// else the best of a few isotropic roughnesses. Deterministic.
GgxApproximation fit_ggx_approximation(const FittedBrdf& brdf, const ApproximationGrid& grid = {});

/// True when the stand-in is anisotropic and its axes are turned by more than 0.5 deg from the
/// tangent: the renderer must then rotate its tangent frame (no material has the parameter).
inline bool needs_tangent_rotation(const GgxApproximation& a) {
  return !a.isotropic && a.ggx.alpha_x != a.ggx.alpha_y &&
         std::abs(a.ggx.tangent_angle) > 0.5 * kPi / 180.0;
}

/// The model's own parameters of an analytic GGX (the inverse of the stand-in): one elliptical
/// lobe with the closed-form profile at nu = beta = 1 (model/model_parameters.h,
/// is_ggx_profile), axes (alpha_x, alpha_y) turned by the tangent angle, F = r0 + (1 - r0)
/// (1 - c)^5 and rho_d. FittedBrdf of these equals AnisotropicGgx up to rounding.
FitParameters model_of_ggx(const GgxParameters& ggx);

/// rel_rms_cos of any BRDF against the reconstruction on the grid (the test of the number
/// fit_ggx_approximation reports).
double approximation_error(const FittedBrdf& brdf, const BrdfFunction& stand_in,
                           const ApproximationGrid& grid = {});

/// The weights w_c in [0, upper_c] that minimise rel_rms_cos (same grid and weights) of
/// specular(k1, k2) + w_c shape(k1, k2) against the reconstruction: per channel a
/// one-dimensional least squares, clamped (the error is a parabola in w_c).
Rgb fit_diffuse_weights(const FittedBrdf& brdf, const std::function<Rgb(const Vec3&, const Vec3&)>& specular,
                        const std::function<double(const Vec3&, const Vec3&)>& shape, const Rgb& upper,
                        const ApproximationGrid& grid = {});

}  // namespace brdfmap
