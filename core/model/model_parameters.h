// The parameters of a fitted BRDF (docs/method.md eq. 1-10): the density form, the mixtures or
// the closed-form profile of each lobe, and the diffuse albedo and specular amplitude. The model
// layer evaluates them (microfacet_density.h, fitted_brdf.h); the fitter (core/fit) produces
// them, so they live here, below both.
#pragma once

#include <algorithm>
#include <cmath>
#include <vector>

#include "math/conventions.h"
#include "model/body_reflection.h"
#include "model/measured_response.h"

namespace brdfmap {

/// Which microfacet density family is fitted.
enum class DensityForm {
  separable,    ///< the paper: p = rho_s u(theta) v(phi)
  slope_space,  ///< constrained mixtures over rotated slope space, p = q(x, y) / cos^3 theta
  /// Constrained mixtures over the rotated projected disk, x = sin theta cos(phi - phi0),
  /// y = sin theta sin(phi - phi0) (the tangential components of h), p = q(x, y). Bounded
  /// coordinates keep heavy (GGX-like) tails from stretching the mixtures. Name "disk".
  projected_disk,
  /// Elliptical radial profile (the default):
  /// p = rho_s u(zeta) / (pi a_x a_y (1 + s)^(3/2) cos^4 theta_h) with
  /// s = (x / a_x)^2 + (y / a_y)^2 over rotated slopes and zeta = sqrt(1 - (1 + s)^(-1/2)); u a
  /// constrained mixture over zeta (model/microfacet_density.h). Exactly GGX for u = 1 - zeta^2;
  /// rotation invariant when a_x = a_y. Name "elliptical".
  elliptical,
};

/// The elliptical form's radial profile u(zeta) (model/microfacet_density.h).
enum class ProfileShape {
  mixture,    ///< a constrained Gaussian mixture over zeta (semi-parametric)
  /// The closed form u = (1 + s)^(3/2) (1 + beta s / nu)^-(nu + 1): a Student-t slope
  /// distribution, GGX for beta = nu = 1 and Beckmann's Gaussian slopes as nu grows. Name
  /// "student-t".
  student_t,
};

/// A constrained Gaussian mixture (docs/method.md eq. 7-10): component k (1-based) has mean
/// offset + spacing * k and standard deviation spacing; weights are >= 0 and sum to 1.
/// period > 0 makes the components wrapped (periodic) with that period; 0 = not periodic.
struct MixtureParameters {
  std::vector<double> weights;
  double offset = 0.0;   ///< Gamma (for u) or Lambda (for v), radians or slope units
  double spacing = 0.1;  ///< tau (for u) or sigma (for v)
  double period = 0.0;
};

/// One microfacet density p(h).
///  separable:   p = rho_s * u(theta_h) * v(phi_h)                         (the paper, eq. 5)
///  slope_space: p = rho_s * u(x) * v(y) / cos^3 theta_h, with x = tan theta_h cos(phi_h - phi0),
///               y = tan theta_h sin(phi_h - phi0)
///  projected_disk: p = rho_s * u(x) * v(y), x = sin theta_h cos(phi_h - phi0),
///               y = sin theta_h sin(phi_h - phi0)
///  elliptical: p = rho_s * u(zeta) / (pi alpha_x alpha_y (1 + s)^(3/2) cos^4 theta_h), with
///               s = (x / alpha_x)^2 + (y / alpha_y)^2 over the rotated slopes x, y and
///               zeta = sqrt(1 - (1 + s)^(-1/2)); u is the mixture `u` (profile mixture) or
///               (1 + s)^(3/2) (1 + beta s / nu)^-(nu + 1) (profile student_t, `u` unused);
///               v is unused (one flat component, kept for a uniform layout).
struct DensityParameters {
  DensityForm form = DensityForm::separable;
  double rho_s = 1.0;
  MixtureParameters u;
  MixtureParameters v;
  double phi0 = 0.0;  ///< slope/disk/elliptical rotation (radians); unused for the separable form
  double alpha_x = 1.0;  ///< elliptical: slope scale along the rotated x axis
  double alpha_y = 1.0;  ///< elliptical: slope scale along the rotated y axis
  ProfileShape profile = ProfileShape::mixture;  ///< elliptical: the form of u
  double profile_beta = 1.0;  ///< elliptical student_t: scale of s (> 0)
  double profile_nu = 1.0;    ///< elliptical student_t: tail index (> 0; 1 = GGX)
};

/// One GGX lobe: the elliptical form with the closed-form profile at nu = beta = 1, axes
/// (alpha_x, alpha_y) turned by phi0, rho_s 1 (the unused mixtures one flat component each).
inline DensityParameters ggx_lobe(double alpha_x, double alpha_y, double phi0) {
  DensityParameters p;
  p.form = DensityForm::elliptical;
  p.profile = ProfileShape::student_t;
  p.profile_beta = 1.0;
  p.profile_nu = 1.0;
  p.rho_s = 1.0;
  p.u = {{1.0}, 0.0, 1.0, 0.0};
  p.v = {{1.0}, 0.0, kTwoPi, kTwoPi};
  p.alpha_x = alpha_x;
  p.alpha_y = alpha_y;
  p.phi0 = phi0;
  return p;
}

/// True for the closed-form profile with tail index nu = 1 exactly: Trowbridge-Reitz (GGX) of
/// roughness (alpha_x, alpha_y) / sqrt(beta). Its density and its normalisers g are elementary
/// (no table: model/microfacet_density.h, model/shadowing_table.h), so a GGX lobe evaluates to
/// rounding.
inline bool is_ggx_profile(const DensityParameters& p) {
  return p.form == DensityForm::elliptical && p.profile == ProfileShape::student_t && p.profile_nu == 1.0;
}

/// The rise term (1 - c)^n of the specular amplitude, c = k1.h clamped to [0, 1]: n = 5 is
/// Schlick's Fresnel rise; n = 1 a lobe whose amplitude changes linearly in c (fitted with
/// b = -a, F = a c: a sheen or Ward-like lobe that brightens towards grazing less than a
/// shadowed microfacet lobe does). Other n > 0 through std::pow.
inline double rise_term(double cos_d, double exponent) {
  // Clamp: rounding can put k.h a hair outside [0, 1]; (1 - c)^n must stay in [0, 1].
  const double m = 1.0 - std::clamp(cos_d, 0.0, 1.0);
  if (exponent == 5.0) {
    const double m2 = m * m;
    return m2 * m2 * m;
  }
  if (exponent == 1.0) return m;
  return std::pow(m, exponent);
}

/// The exponents the fitter chooses between (FitOptions::rise_exponent).
constexpr double kSchlickRiseExponent = 5.0;
constexpr double kLinearRiseExponent = 1.0;
/// The range a model file may hold (FittedBrdf rejects others).
constexpr double kMinRiseExponent = 0.5;
constexpr double kMaxRiseExponent = 10.0;

/// The fitted BRDF: f_r = rho_d / pi * body factor + rho(k1, k2) per channel (docs/method.md
/// eq. 1; the body factor is 1 for Lambert's term, model/body_reflection.h).
struct FitParameters {
  Rgb rho_d{0.0, 0.0, 0.0};       ///< diffuse albedo per channel
  /// The body reflection's form: Lambert (the default, as every older fit) or coated.
  BodyReflection body;
  /// Specular amplitude per channel: F_c(c) = fresnel_r0[c] + fresnel_rise[c] (1 - c)^n,
  /// c = k1.h, n = fresnel_exponent. Schlick's form (eq. 3) is n = 5, fresnel_rise = 1 -
  /// fresnel_r0; a fitted amplitude has both free (F >= 0), since p is scale invariant and F is
  /// then the only magnitude knob.
  Rgb fresnel_r0{0.04, 0.04, 0.04};
  Rgb fresnel_rise{0.96, 0.96, 0.96};
  double fresnel_exponent = kSchlickRiseExponent;  ///< n above: 5 (Schlick) or 1 (linear)
  /// F_c(cos_d), cos_d = k1.h (clamped to [0, 1]). Inline: the renderer calls it per channel,
  /// light and pixel.
  double amplitude(int channel, double cos_d) const {
    return fresnel_r0[channel] + fresnel_rise[channel] * rise_term(cos_d, fresnel_exponent);
  }
  /// Sets Schlick's form with R_s = r0 per channel.
  void set_schlick(const Rgb& r0) {
    fresnel_r0 = r0;
    fresnel_exponent = kSchlickRiseExponent;
    for (int c = 0; c < 3; ++c) fresnel_rise[c] = 1.0 - r0[c];
  }
  /// One density shared by all channels, or three (one per channel) when fitted per channel.
  std::vector<DensityParameters> lobes;
  /// How the instrument read the material (model/measured_response.h): not part of the material
  /// (FittedBrdf, renderers and exports ignore it); AsMeasuredBrdf applies it. Identity unless
  /// the fit found the table's peak read through a spot.
  MeasuredResponse response;
};

/// True when `a` and `b` hold the same numbers bit for bit (every field; +0 and -0 differ):
/// the same model, whose values a caller computed for one may reuse for the other.
bool identical(const FitParameters& a, const FitParameters& b);

}  // namespace brdfmap
