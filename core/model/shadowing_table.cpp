// Shadowing normalisers g(k) and <h.n> by quadrature, tabulated over (theta_k, phi_k).
#include "model/shadowing_table.h"

#include <algorithm>
#include <cmath>

#include "math/errors.h"
#include "math/fast_atan2.h"

namespace brdfmap {

ShadowingTable::ShadowingTable(const MicrofacetDensity& density,
                               const ShadowingResolution& resolution)
    : theta_count_(resolution.table_theta), phi_count_(resolution.table_phi) {
  if (theta_count_ < 2 || phi_count_ < 2) {
    throw InvalidArgument("ShadowingTable: expected at least 2 x 2 table nodes");
  }
  node_step_ = 1.0 / (theta_count_ - 1);
  node_thetas_.resize(theta_count_);
  for (int i = 0; i < theta_count_; ++i) node_thetas_[i] = node_theta(i);
  inverse_widths_.resize(theta_count_ - 1);
  for (int i = 0; i + 1 < theta_count_; ++i) inverse_widths_[i] = 1.0 / (node_thetas_[i + 1] - node_thetas_[i]);
  phi_step_ = kTwoPi / phi_count_;
  const std::vector<QuadratureNode> nodes =
      hemisphere_quadrature(resolution.quadrature_theta, resolution.quadrature_phi);
  // p at every node once, pre-multiplied by the solid-angle weight.
  std::vector<double> weighted_p(nodes.size());
  double mean_cosine = 0.0;
  for (std::size_t q = 0; q < nodes.size(); ++q) {
    weighted_p[q] = density.evaluate(nodes[q].direction) * nodes[q].weight;
    mean_cosine += nodes[q].direction.z * weighted_p[q];
  }
  mean_cosine_ = mean_cosine;
  // Why a relative floor: see floor(). A zero density (all weights 0) gives floor 0 and
  // g = 0; FittedBrdf treats a zero <h.n> as "no specular lobe".
  floor_ = 1e-9 * mean_cosine_;
  values_.assign(static_cast<std::size_t>(theta_count_) * phi_count_, 0.0);
  const double dphi = kTwoPi / phi_count_;
  // An isotropic density has an isotropic g: integrate one azimuth and copy it, so the table
  // (and every BRDF value built from it) is exactly invariant under rotation about the normal.
  const bool isotropic = density.isotropic();
  isotropic_ = isotropic;
  // The elliptical form depends on slopes through s = (x / a_x)^2 + (y / a_y)^2 only, so
  // p(h) = p(-h_x, -h_y, h_z) and g(theta, phi + pi) = g(theta, phi): half the azimuths suffice.
  const bool point_symmetric =
      density.parameters().form == DensityForm::elliptical && phi_count_ % 2 == 0;
  const int half = phi_count_ / 2;
  for (int i = 0; i < theta_count_; ++i) {
    for (int j = 0; j < phi_count_; ++j) {
      if (isotropic && j > 0) {
        values_[static_cast<std::size_t>(i) * phi_count_ + j] = values_[static_cast<std::size_t>(i) * phi_count_];
        continue;
      }
      if (point_symmetric && j >= half) {
        values_[static_cast<std::size_t>(i) * phi_count_ + j] =
            values_[static_cast<std::size_t>(i) * phi_count_ + j - half];
        continue;
      }
      const Vec3 k = direction_from_spherical(node_theta(i), j * dphi);
      double sum = 0.0;
      for (std::size_t q = 0; q < nodes.size(); ++q) {
        const double cosine = nodes[q].direction.dot(k);
        if (cosine > 0.0) sum += cosine * weighted_p[q];
      }
      values_[static_cast<std::size_t>(i) * phi_count_ + j] = std::max(sum, floor_);
    }
  }
}

double ShadowingTable::node_theta(int i) const {
  const double x = 1.0 - i * node_step_;
  return kHalfPi * (1.0 - x * x);
}

double ShadowingTable::g(const Vec3& k) const {
  // theta = atan2(|k_xy|, k_z) and phi = atan2(k_y, k_x) need no normalisation of k (both are
  // scale invariant) and are the angles of spherical_from_direction() within 1e-9 rad
  // (math/fast_atan2.h), far below the node spacing. An isotropic table has equal values
  // along phi, so its phi is not computed at all.
  const double radius = std::sqrt(k.x * k.x + k.y * k.y);
  const double theta = fast_atan2(radius, k.z);
  if (isotropic_) return interpolate(theta, 0.0);
  double phi = fast_atan2(k.y, k.x);
  if (phi < 0.0) phi += kTwoPi;
  if (phi >= kTwoPi) phi = 0.0;
  return interpolate(theta, phi);
}

double ShadowingTable::g_at(double theta, double phi) const {
  return interpolate(theta, isotropic_ ? 0.0 : wrap_angle(phi));
}

double ShadowingTable::interpolate(double theta, double wrapped_phi) const {
  // Directions below the horizon never reach here from FittedBrdf; clamp theta to the table
  // so a caller passing one still gets a finite value. Node i is at
  // theta = pi/2 (1 - (1 - i step)^2), so i = (1 - sqrt(1 - theta / (pi/2))) / step.
  const double t = std::clamp(theta, 0.0, kHalfPi);
  const double ti = (1.0 - std::sqrt(1.0 - t / kHalfPi)) / node_step_;
  const int i0 = std::min(static_cast<int>(ti), theta_count_ - 2);
  const double wt = std::clamp((t - node_thetas_[i0]) * inverse_widths_[i0], 0.0, 1.0);
  // wrapped_phi < 2 pi, but the quotient can round up to phi_count: that node is node 0.
  const double pj = wrapped_phi / phi_step_;
  const int whole = static_cast<int>(pj);
  const int j0 = whole >= phi_count_ ? whole - phi_count_ : whole;
  const int j1 = j0 + 1 == phi_count_ ? 0 : j0 + 1;
  // pj >= 0, so truncation is floor (and needs no libm call).
  const double wp = pj - static_cast<double>(whole);
  const double* row0 = &values_[static_cast<std::size_t>(i0) * phi_count_];
  const double* row1 = row0 + phi_count_;
  const double a = row0[j0] * (1.0 - wp) + row0[j1] * wp;
  const double b = row1[j0] * (1.0 - wp) + row1[j1] * wp;
  return std::max(a * (1.0 - wt) + b * wt, floor_);
}

double ShadowingTable::direct_g(const MicrofacetDensity& density,
                                const std::vector<QuadratureNode>& nodes, const Vec3& k) {
  double sum = 0.0;
  for (const QuadratureNode& node : nodes) {
    const double cosine = node.direction.dot(k);
    if (cosine > 0.0) sum += cosine * density.evaluate(node.direction) * node.weight;
  }
  return sum;
}

}  // namespace brdfmap
