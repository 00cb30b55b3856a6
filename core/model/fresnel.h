// Schlick's approximation of the Fresnel reflectance (docs/method.md eq. 3).
#pragma once

namespace brdfmap {

/// F(c) = R_s + (1 - R_s)(1 - c)^5 with c = k.h (the same for k1 and k2).
inline double schlick_fresnel(double r_s, double cos_theta_d) {
  // Clamp: rounding can put k.h a hair outside [0, 1]; (1 - c)^5 must stay in [0, 1].
  const double c = cos_theta_d < 0.0 ? 0.0 : (cos_theta_d > 1.0 ? 1.0 : cos_theta_d);
  const double m = 1.0 - c;
  const double m2 = m * m;
  return r_s + (1.0 - r_s) * m2 * m2 * m;
}

}  // namespace brdfmap
