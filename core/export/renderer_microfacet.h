// The microfacet pieces the renderers' own stand-in BSDFs share (renderer_bsdf.h): the GGX
// (Trowbridge-Reitz) distribution in a turned tangent frame, Smith's Lambda, the exact
// dielectric and conductor Fresnel terms, and the rough-interface transmittance Mitsuba 3's
// roughplastic tabulates.
#pragma once

#include <algorithm>
#include <vector>

#include "math/conventions.h"

namespace brdfmap {

/// GGX with roughnesses alpha_x along the tangent turned by `tangent_angle` and alpha_y across.
class GgxMicrofacets {
 public:
  GgxMicrofacets(double alpha_x, double alpha_y, double tangent_angle = 0.0);

  /// D(m) = 1 / (pi ax ay (mx^2/ax^2 + my^2/ay^2 + mz^2)^2) for a unit m, 0 below the horizon.
  double distribution(const Vec3& m) const;
  /// Lambda(k) = (sqrt(1 + alpha(phi)^2 tan^2 theta) - 1) / 2.
  double lambda(const Vec3& k) const;
  /// Separable Smith masking of one direction, 1 / (1 + Lambda) (Mitsuba's smith_g1).
  double masking(const Vec3& k) const { return 1.0 / (1.0 + lambda(k)); }
  /// Height-correlated masking-shadowing 1 / (1 + Lambda(k1) + Lambda(k2)) (pbrt-v4, MaterialX).
  double correlated_masking(const Vec3& k1, const Vec3& k2) const {
    return 1.0 / (1.0 + lambda(k1) + lambda(k2));
  }
  /// The microfacet reflection without its Fresnel term, D(h) G / (4 cos_i cos_o), h the half
  /// vector, G separable (Mitsuba) or height-correlated (pbrt-v4, MaterialX).
  double reflection(const Vec3& k1, const Vec3& k2, bool correlated) const {
    const Vec3 h = half_vector(k1, k2);
    const double masking_shadowing = correlated ? correlated_masking(k1, k2) : masking(k1) * masking(k2);
    return distribution(h) * masking_shadowing / (4.0 * k1.z * k2.z);
  }
  double alpha_x() const { return alpha_x_; }
  double alpha_y() const { return alpha_y_; }

 private:
  Vec3 to_tangent_frame(const Vec3& k) const;
  double alpha_x_, alpha_y_, cos_t_, sin_t_;
};

/// Unpolarised Fresnel reflectance of a conductor of complex index eta + i k at cos theta_i.
double conductor_fresnel(double cos_i, double eta, double k);

/// The fraction of light arriving at cos theta = mu that an isotropic GGX dielectric interface
/// (relative index eta) transmits, as Mitsuba 3 defines it for roughplastic: the mean over
/// visible normals m of (1 - F(wi.m)) G1(wt, m), wt the refracted direction. Midpoint rule on
/// an n x n grid of the visible-normal sample square.
double rough_transmittance(double mu, double alpha, double eta, int n = 32);

/// The same mean of F(wi.m) G1(wr, m) over the reflected directions wr (Mitsuba's
/// eval_reflectance), and its cosine-weighted hemispherical average 2 int R(mu) mu dmu over
/// `mu_steps` equally spaced mu in [0, 1] (roughplastic's internal reflectance, eta < 1).
double rough_reflectance(double mu, double alpha, double eta, int n = 32);
double rough_reflectance_average(double alpha, double eta, int mu_steps = 64, int n = 128);

/// The directional albedo at cos theta = mu of GGX reflection off a dielectric (index eta) with
/// the height-correlated masking: the mean over visible normals of F(wi.m) G2(wi, wr) / G1(wi).
double dielectric_specular_albedo(double mu, double alpha, double eta, int n = 32);

/// f(mu) tabulated at `nodes` equally spaced mu in [0, 1] and read back by linear
/// interpolation (Mitsuba's roughplastic reads its transmittance table so).
class MuTable {
 public:
  MuTable() = default;
  template <class F>
  MuTable(int nodes, F f) {
    for (int i = 0; i < nodes; ++i) values_.push_back(f(std::max(1e-6, static_cast<double>(i) / (nodes - 1))));
  }
  double operator()(double mu) const;

 private:
  std::vector<double> values_;
};

}  // namespace brdfmap
