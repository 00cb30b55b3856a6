// The microfacet density p(h) of the semi-parametric Ashikhmin-Shirley model, in its four forms
// (model/model_parameters.h, DensityParameters):
//
//   separable   p(h) = rho_s u(theta_h) v(phi_h)                                  (eq. 5-10)
//   slope_space p(h) = rho_s u(x) v(y) / cos^3 theta_h,  x = tan theta_h cos(phi_h - phi0),
//                                                         y = tan theta_h sin(phi_h - phi0)
//
//   projected_disk p(h) = rho_s u(x) v(y),  x = sin theta_h cos(phi_h - phi0), y = ...
//   elliptical  p(h) = rho_s u(zeta) / (pi a_x a_y (1 + s)^(3/2) cos^4 theta_h),
//               s = (x / a_x)^2 + (y / a_y)^2 over the rotated slopes,
//               zeta = sqrt(1 - (1 + s)^(-1/2)); u a mixture over zeta, or the closed form
//               u = (1 + s)^(3/2) (1 + beta s / nu)^-(nu + 1) (profile student_t)
//
// u and v are constrained Gaussian mixtures (math/constrained_gmm.h); in the separable form v
// is wrapped with the azimuth period (2 pi or pi). The slope form draws elliptical lobes whose
// width in theta depends on phi (brushed metal, satin), which the separable product cannot.
//
// The elliptical form is the default. u is a constrained mixture over zeta in (-1, 1), fitted
// to the binned profile mirrored about zeta = 0 (p depends on s only, so the profile is even):
// the lobe's peak is then an interior, flat maximum, not a boundary the Gaussians must end at.
// GGX (Trowbridge-Reitz) with roughness (a_x, a_y) is exactly u = 1 - zeta^2; other widths and
// Beckmann-like lobes give smooth even functions vanishing at |zeta| = 1 -- which a few
// constrained Gaussians of one width follow, where the peak and the long tail of the lobe would
// need very different widths in theta or in slopes. rho_s only scales p (scale invariance).
// Every level set is
// an ellipse in slope space: an isotropic lobe (a_x = a_y) is exactly rotation invariant, an
// anisotropic one keeps one profile shape along every azimuth (no cross-shaped artefacts of a
// product of two 1-D functions), and the 1-D profile is fitted from all azimuths at once, so
// where some azimuths were not measured it is still determined.
//
// This class is the one place p(h) is written; every evaluation (quadrature, the fitted BRDF,
// the fitter's per-sample passes) goes through evaluate() or its tabulated twin evaluate_fast().
#pragma once

#include <cmath>

#include "model/model_parameters.h"
#include "math/constrained_gmm.h"
#include "math/conventions.h"

namespace brdfmap {

/// Slope-space coordinates of a unit half vector with h.z > 0, rotated by phi0.
struct SlopeCoordinates {
  double x = 0.0;
  double y = 0.0;
};

/// x = tan(theta) cos(phi - phi0), y = tan(theta) sin(phi - phi0). Needs h.z > 0.
SlopeCoordinates slope_coordinates(const Vec3& h, double phi0);
/// x = sin(theta) cos(phi - phi0), y = sin(theta) sin(phi - phi0): the projected disk.
SlopeCoordinates disk_coordinates(const Vec3& h, double phi0);

/// The elliptical form's coordinate zeta(s) = sqrt(1 - (1 + s)^(-1/2)) in [0, 1): ~ r / sqrt 2
/// near the peak (so an even, smooth function of the elliptical radius r = sqrt s stays smooth
/// in zeta, mirrored to negative zeta), and 1 - zeta ~ 1 / (2 r) in the tail, which keeps
/// several times more of [0, 1] for the tail than s / (1 + s) would.
inline double elliptical_coordinate(double s) { return std::sqrt(1.0 - 1.0 / std::sqrt(1.0 + s)); }

/// (1 + s)^(3/2): the profile u(zeta) = q(s) (1 + s)^(3/2) pi a_x a_y, q = p cos^4 theta_h the
/// facet mass per unit slope area. For GGX of roughness (a_x, a_y), u = 1 - zeta^2 exactly.
inline double elliptical_profile_factor(double s) {
  const double root = std::sqrt(1.0 + s);
  return (1.0 + s) * root;
}

/// (1 + beta s / nu)^-(nu + 1): the Student-t slope distribution of the closed-form profile
/// (model_parameters.h, ProfileShape::student_t), up to its normalisation (p is scale invariant).
/// GGX for beta = nu = 1; exp(-beta s) (Beckmann) as nu grows.
inline double student_t_slopes(double s, double beta, double nu) {
  if (nu == 1.0) {
    // GGX: (1 + beta s)^-2 without the exponential and logarithm (exact to rounding).
    const double inverse = 1.0 / (1.0 + beta * s);
    return inverse * inverse;
  }
  return std::exp(-(nu + 1.0) * std::log1p(beta * s / nu));
}

/// Whether a MicrofacetDensity tabulates its mixtures for evaluate_fast: `tabulated` (the
/// default), or `exact` for a density only ever evaluated exactly, where the tables (4096 nodes
/// of a mixture each) would cost more than the evaluations: evaluate_fast is then evaluate.
enum class DensityLookups { tabulated, exact };

/// Evaluates p(h). Immutable, thread-safe.
class MicrofacetDensity {
 public:
  /// Throws InvalidArgument when the parameters are not a valid density (empty or negative
  /// weights, non-positive spacing, non-finite values).
  explicit MicrofacetDensity(const DensityParameters& parameters,
                             DensityLookups lookups = DensityLookups::tabulated);

  /// p(h) for a unit half vector, the mixtures summed exactly; 0 near and below the horizon.
  double evaluate(const Vec3& h) const;
  /// p(h) with u and v read from tables (math/constrained_gmm.h MixtureLookup, ~1e-5 of the
  /// peak): for evaluating very many half vectors. Same coordinates and horizon guard.
  /// evaluate() itself for a density built with DensityLookups::exact.
  double evaluate_fast(const Vec3& h) const;

  /// True when p is exactly invariant under rotation about the normal (elliptical form with
  /// alpha_x == alpha_y).
  bool isotropic() const;
  /// The elliptical form's profile u(zeta), zeta in [0, 1) (0 for the other forms).
  double profile(double zeta) const;

  const DensityParameters& parameters() const { return parameters_; }
  const ConstrainedGmm& u() const { return u_; }
  const ConstrainedGmm& v() const { return v_; }

 private:
  /// p(h) of every form, the only place it is written: u and v are the mixtures (exact) or
  /// their lookups (fast); kFast takes the elliptical form's rearranged arithmetic.
  template <bool kFast, class U, class V>
  double evaluate_with(const Vec3& h, const U& u, const V& v) const;
  /// The elliptical form of evaluate_with() with the rotation and scales folded into constants.
  template <class U>
  double elliptical_fast(const Vec3& h, const U& u) const;

  DensityParameters parameters_;
  ConstrainedGmm u_;
  ConstrainedGmm v_;
  MixtureLookup u_lookup_;
  MixtureLookup v_lookup_;
  double cos_phi0_;  ///< cos(parameters_.phi0), computed once
  double sin_phi0_;  ///< sin(parameters_.phi0)
  // Elliptical form only (evaluate_fast): the rotation by phi0 and the scaling by 1/alpha in
  // one step, and rho_s / (pi a_x a_y).
  double cos_over_alpha_x_ = 0.0;
  double sin_over_alpha_x_ = 0.0;
  double cos_over_alpha_y_ = 0.0;
  double sin_over_alpha_y_ = 0.0;
  double elliptical_scale_ = 0.0;
  bool student_t_ = false;  ///< elliptical with the closed-form profile
  bool ggx_ = false;        ///< the closed form with nu = 1 (is_ggx_profile): no lookup at all
  bool exact_ = false;      ///< DensityLookups::exact: no lookups, evaluate_fast is evaluate
};

/// Converts MixtureParameters (model_parameters.h) to the math-layer mixture.
ConstrainedGmm to_constrained_gmm(const MixtureParameters& mixture);

}  // namespace brdfmap
