#include "export/renderer_microfacet.h"

#include <algorithm>
#include <cmath>

#include "export/renderer_material.h"

namespace brdfmap {

GgxMicrofacets::GgxMicrofacets(double alpha_x, double alpha_y, double tangent_angle)
    : alpha_x_(alpha_x), alpha_y_(alpha_y), cos_t_(std::cos(tangent_angle)), sin_t_(std::sin(tangent_angle)) {}

Vec3 GgxMicrofacets::to_tangent_frame(const Vec3& k) const {
  return {cos_t_ * k.x + sin_t_ * k.y, -sin_t_ * k.x + cos_t_ * k.y, k.z};
}

double GgxMicrofacets::distribution(const Vec3& m) const {
  if (m.z <= 0.0) return 0.0;
  const Vec3 t = to_tangent_frame(m);
  const double s = t.x * t.x / (alpha_x_ * alpha_x_) + t.y * t.y / (alpha_y_ * alpha_y_) + t.z * t.z;
  return 1.0 / (kPi * alpha_x_ * alpha_y_ * s * s);
}

double GgxMicrofacets::lambda(const Vec3& k) const {
  const Vec3 t = to_tangent_frame(k);
  const double projected = alpha_x_ * alpha_x_ * t.x * t.x + alpha_y_ * alpha_y_ * t.y * t.y;
  if (projected == 0.0) return 0.0;
  return 0.5 * (std::sqrt(1.0 + projected / (t.z * t.z)) - 1.0);
}

double conductor_fresnel(double cos_i, double eta, double k) {
  // k = 0 is a dielectric (and eta = 1, k = 0 no interface at all, where the form below is 0 / 0
  // at grazing incidence).
  if (k == 0.0) return dielectric_fresnel(cos_i, eta);
  const double c = std::clamp(cos_i, 0.0, 1.0);
  const double cos2 = c * c, sin2 = 1.0 - cos2;
  const double base = eta * eta - k * k - sin2;
  const double a2b2 = std::sqrt(base * base + 4.0 * eta * eta * k * k);
  const double a = std::sqrt(std::max(0.0, 0.5 * (a2b2 + base)));
  const double rs = (a2b2 + cos2 - 2.0 * a * c) / (a2b2 + cos2 + 2.0 * a * c);
  const double rp = rs * (cos2 * a2b2 + sin2 * sin2 - 2.0 * a * c * sin2) /
                    (cos2 * a2b2 + sin2 * sin2 + 2.0 * a * c * sin2);
  return 0.5 * (rs + rp);
}

namespace {

/// A visible normal of isotropic GGX for wi (Heitz 2018, by stretching), from (u1, u2).
Vec3 visible_normal(const Vec3& wi, double alpha, double u1, double u2) {
  const Vec3 v = Vec3{alpha * wi.x, alpha * wi.y, wi.z}.normalized();
  const double lensq = v.x * v.x + v.y * v.y;
  const Vec3 t1 = lensq > 0.0 ? Vec3{-v.y, v.x, 0.0} * (1.0 / std::sqrt(lensq)) : Vec3{1.0, 0.0, 0.0};
  const Vec3 t2 = v.cross(t1);
  const double r = std::sqrt(u1), phi = kTwoPi * u2;
  const double p1 = r * std::cos(phi);
  const double s = 0.5 * (1.0 + v.z);
  const double p2 = (1.0 - s) * std::sqrt(std::max(0.0, 1.0 - p1 * p1)) + s * r * std::sin(phi);
  const Vec3 n = t1 * p1 + t2 * p2 + v * std::sqrt(std::max(0.0, 1.0 - p1 * p1 - p2 * p2));
  return Vec3{alpha * n.x, alpha * n.y, std::max(0.0, n.z)}.normalized();
}

/// Mean over visible normals of `term(wi, m)` on an n x n midpoint grid.
template <class Term>
double visible_normal_mean(double mu, double alpha, int n, Term term) {
  mu = std::clamp(mu, 1e-6, 1.0);
  const Vec3 wi{std::sqrt(1.0 - mu * mu), 0.0, mu};
  double sum = 0.0;
  for (int a = 0; a < n; ++a) {
    for (int b = 0; b < n; ++b) sum += term(wi, visible_normal(wi, alpha, (a + 0.5) / n, (b + 0.5) / n));
  }
  return sum / (static_cast<double>(n) * n);
}

/// Mitsuba's smith_g1(v, m): G1 of v, 0 when v sees the back of the facet m.
double sided_masking(const Vec3& v, const Vec3& m, double alpha) {
  if (v.dot(m) * v.z <= 0.0) return 0.0;
  return GgxMicrofacets(alpha, alpha).masking(v);
}

}  // namespace

double rough_transmittance(double mu, double alpha, double eta, int n) {
  return visible_normal_mean(mu, alpha, n, [&](const Vec3& wi, const Vec3& m) {
    const double c = wi.dot(m);
    const double fresnel = dielectric_fresnel(c, eta);
    if (fresnel >= 1.0) return 0.0;
    // Refraction through m into the lower side: wt = m (c / eta - cos_t) - wi / eta.
    const double cos_t = std::sqrt(std::max(0.0, 1.0 - (1.0 - c * c) / (eta * eta)));
    const Vec3 wt = m * (c / eta - cos_t) - wi * (1.0 / eta);
    if (wt.z >= 0.0) return 0.0;
    return (1.0 - fresnel) * sided_masking(wt, m, alpha);
  });
}

double rough_reflectance(double mu, double alpha, double eta, int n) {
  return visible_normal_mean(mu, alpha, n, [&](const Vec3& wi, const Vec3& m) {
    const double c = wi.dot(m);
    const Vec3 wr = m * (2.0 * c) - wi;
    if (wr.z <= 0.0) return 0.0;
    return dielectric_fresnel(c, eta) * sided_masking(wr, m, alpha);
  });
}

double dielectric_specular_albedo(double mu, double alpha, double eta, int n) {
  return visible_normal_mean(mu, alpha, n, [&](const Vec3& wi, const Vec3& m) {
    const double c = wi.dot(m);
    const Vec3 wr = m * (2.0 * c) - wi;
    if (wr.z <= 0.0) return 0.0;
    const GgxMicrofacets ggx(alpha, alpha);
    return dielectric_fresnel(c, eta) * (1.0 + ggx.lambda(wi)) * ggx.correlated_masking(wi, wr);
  });
}

double MuTable::operator()(double mu) const {
  const double x = std::clamp(mu, 0.0, 1.0) * (values_.size() - 1);
  const std::size_t i = std::min(static_cast<std::size_t>(x), values_.size() - 2);
  return values_[i] + (x - i) * (values_[i + 1] - values_[i]);
}

double rough_reflectance_average(double alpha, double eta, int mu_steps, int n) {
  double sum = 0.0;
  for (int i = 0; i < mu_steps; ++i) {
    const double mu = std::max(1e-6, static_cast<double>(i) / (mu_steps - 1));
    sum += rough_reflectance(mu, alpha, eta, n) * mu;
  }
  return 2.0 * sum / mu_steps;
}

}  // namespace brdfmap
