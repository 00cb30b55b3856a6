// A measured paint's reflectance as a synthetic truth outside the fitted model's family (the
// model is GGX with a Schlick-form amplitude and a Schlick-form body fall-off,
// model/body_reflection.h): a clear coat of refractive index eta over a Lambertian base.
//
//   f(k1, k2) = F(k1.h) S(k1, k2) + rho_d / pi * T(cos theta_i) T(cos theta_o) / T(1)^2
//   S         = (1 - w) GGX(alpha) + w GGX(alpha_2)        (two-scale roughness, w >= 0)
//   GGX(a)    = D_a(h) G1_a(k1) G1_a(k2) / (4 cos theta_i cos theta_o)
//   F, T = 1 - F: the exact unpolarised Fresnel reflectance of a dielectric of index eta
//
// The body is the light refracted into the coat, scattered by the base and refracted out: it is
// weighted by the coat's transmission at both ends (normalised to the value at normal incidence,
// so rho_d is the albedo seen from above) and falls off towards grazing as paints do. An
// instrument's aperture can be simulated: the value is then the mean over the outgoing
// directions of a cone of half-angle `aperture` about k2 (the centre and two rings of 8), which
// blurs the peak as a goniometer's detector does. The value is reciprocal without the aperture.
#pragma once

#include "math/conventions.h"
#include "table/brdf_function.h"

namespace brdfmap {

struct CoatedPaintParameters {
  double eta = 1.5;        ///< refractive index of the clear coat (> 1)
  double alpha = 0.08;     ///< GGX roughness of the coat (> 0)
  double alpha_2 = 0.3;    ///< second roughness scale (two-scale: w > 0)
  double second_weight = 0.0;  ///< w in [0, 1]
  Rgb rho_d{0.3, 0.15, 0.05};  ///< the base's albedo, in [0, 1]
  double aperture = 0.0;   ///< detector half-angle (radians, [0, 0.2]); 0 = a point detector
};

class CoatedPaint final : public BrdfFunction {
 public:
  /// Throws InvalidArgument naming a parameter outside its range.
  explicit CoatedPaint(const CoatedPaintParameters& parameters);
  /// Zero for directions on or below the horizon.
  std::optional<Rgb> evaluate(const Vec3& k1, const Vec3& k2) const override;
  /// The unpolarised Fresnel reflectance of the coat at cos theta = c.
  double fresnel(double c) const;

 private:
  Rgb point_value(const Vec3& k1, const Vec3& k2) const;
  CoatedPaintParameters parameters_;
  double normal_transmission_squared_ = 1.0;  ///< T(1)^2
};

}  // namespace brdfmap
