// The body (diffuse) reflection of the fitted BRDF: the light that enters the material, is
// scattered inside and leaves again. Lambert's rho_d / pi is the classical term; real paints and
// coated materials fall off towards grazing because the light crosses a smooth interface twice
// (in at theta_i, out at theta_o) and the interface reflects more of it at grazing angles.
//
//   lambert:  f_body = rho_d / pi
//   coated:   f_body = rho_d / pi * T(cos theta_i) * T(cos theta_o),
//             T(c) = 1 - s (1 - c)^5,  s = `grazing` in [0, 1]
//   shadowed: f_body = rho_d / pi * (1 - s (1 - cos theta_i) (1 - cos theta_o)),  s in [0, 1]
//
// T is the transmission 1 - F of Schlick's Fresnel term normalised to 1 at normal incidence
// ((1 - F(c)) / (1 - F(1)) = 1 - (1 - c)^5 for a coat whose F rises to 1): s = 1 is a clear coat's
// full fall-off, s = 0 is Lambert, values between a partly diffuse interface. The product keeps
// the term reciprocal (symmetric in theta_i and theta_o); rho_d stays the value seen at normal
// incidence on both sides, the quantity the diffuse separation estimates.
//
// The shadowed body falls only where both directions are grazing: 1 when either is along the
// normal, 1 - s at both horizons. Measured paints do this (a Mini-Diff V2's scans at theta_i =
// 60 deg fall to 0.5-0.7 of the normal value by theta_s = 75 deg, while theta_s = 75 deg at
// theta_i = 0 stays flat), as a rough body does whose facets shadow the light and mask the view
// together; a product T(theta_i) T(theta_o) cannot, since it falls on either side alone. It is
// reciprocal, never above Lambert, and never negative.
#pragma once

#include <string>

namespace brdfmap {

/// Which body reflection a fitted BRDF carries.
enum class BodyKind {
  lambert,  ///< rho_d / pi (the model of every fit before the coated term existed)
  coated,   ///< rho_d / pi * T(cos theta_i) T(cos theta_o), T(c) = 1 - s (1 - c)^5
  shadowed, ///< rho_d / pi * (1 - s (1 - cos theta_i) (1 - cos theta_o))
};

struct BodyReflection {
  BodyKind kind = BodyKind::lambert;
  double grazing = 0.0;  ///< s of the coated or shadowed term, in [0, 1]; unused for lambert

  /// T(c) = 1 - s (1 - c)^5, c = cos theta clamped to [0, 1].
  double transmission(double cos_theta) const {
    const double c = cos_theta < 0.0 ? 0.0 : (cos_theta > 1.0 ? 1.0 : cos_theta);
    const double m = 1.0 - c;
    const double m2 = m * m;
    return 1.0 - grazing * m2 * m2 * m;
  }
  /// The factor multiplying rho_d / pi: 1 for lambert (exactly), T(cos_i) T(cos_o) when coated,
  /// 1 - s (1 - cos_i) (1 - cos_o) when shadowed.
  double factor(double cos_i, double cos_o) const {
    if (kind == BodyKind::lambert) return 1.0;
    if (kind == BodyKind::shadowed) return 1.0 - grazing * shadowed_pair(cos_i, cos_o);
    return transmission(cos_i) * transmission(cos_o);
  }
  /// (1 - cos_i) (1 - cos_o), both clamped to [0, 1]: the shadowed term's d factor / d(-s).
  static double shadowed_pair(double cos_i, double cos_o) {
    const auto clamp = [](double c) { return c < 0.0 ? 0.0 : (c > 1.0 ? 1.0 : c); };
    return (1.0 - clamp(cos_i)) * (1.0 - clamp(cos_o));
  }
};

const char* to_string(BodyKind kind);  ///< "lambert", "coated", "shadowed"
/// Parses the names of to_string; throws InvalidArgument listing the accepted names.
BodyKind parse_body_kind(const std::string& text);
/// Throws InvalidArgument when the grazing strength is not a finite number in [0, 1].
void validate_body(const BodyReflection& body);

}  // namespace brdfmap
