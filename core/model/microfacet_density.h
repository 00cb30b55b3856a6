// The microfacet density p(h) of the semi-parametric Ashikhmin-Shirley model, in its two forms
// (fit/fit_result.h, DensityParameters):
//
//   separable   p(h) = rho_s u(theta_h) v(phi_h)                                  (eq. 5-10)
//   slope_space p(h) = rho_s u(x) v(y) / cos^3 theta_h,  x = tan theta_h cos(phi_h - phi0),
//                                                         y = tan theta_h sin(phi_h - phi0)
//
// u and v are constrained Gaussian mixtures (math/constrained_gmm.h); in the separable form v
// is wrapped with the azimuth period (2 pi or pi). The slope form draws elliptical lobes whose
// width in theta depends on phi (brushed metal, satin), which the separable product cannot.
#pragma once

#include "fit/fit_result.h"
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

/// Evaluates p(h). Immutable, thread-safe.
class MicrofacetDensity {
 public:
  /// Throws InvalidArgument when the parameters are not a valid density (empty or negative
  /// weights, non-positive spacing, non-finite values).
  explicit MicrofacetDensity(const DensityParameters& parameters);

  /// p(h) for a unit half vector; 0 on or below the horizon.
  double evaluate(const Vec3& h) const;

  const DensityParameters& parameters() const { return parameters_; }
  const ConstrainedGmm& u() const { return u_; }
  const ConstrainedGmm& v() const { return v_; }

 private:
  DensityParameters parameters_;
  ConstrainedGmm u_;
  ConstrainedGmm v_;
};

/// Converts MixtureParameters (fit_result.h) to the math-layer mixture.
ConstrainedGmm to_constrained_gmm(const MixtureParameters& mixture);

}  // namespace brdfmap
