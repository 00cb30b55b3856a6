// Shadowing normalisers g(k) and <h.n>: in closed form for the Student-t profile, otherwise by
// quadrature tabulated over (theta_k, phi_k).
#include "model/shadowing_table.h"

#include <algorithm>
#include <cmath>

#include "math/errors.h"
#include "math/fast_atan2.h"
#include "math/incomplete_beta.h"

namespace brdfmap {

namespace {

// Nodes of the closed form's T table over t in [0, 1] (see the header). 1025 nodes put the
// cubic Hermite interpolation at ~1e-10 of g for nu from 0.6 to 1000.
constexpr int kTailNodes = 1025;

}  // namespace

void ShadowingTable::build_closed_form(const DensityParameters& parameters) {
  const double nu = parameters.profile_nu;
  const double beta = parameters.profile_beta;
  closed_form_ = true;
  cos_phi0_ = std::cos(parameters.phi0);
  sin_phi0_ = std::sin(parameters.phi0);
  alpha_x_ = parameters.alpha_x;
  alpha_y_ = parameters.alpha_y;
  root_beta_ = std::sqrt(beta);
  inverse_beta_ = 1.0 / beta;
  ggx_ = is_ggx_profile(parameters);
  // In the axes' units (X, Y) = (x / a_x, y / a_y) the facet mass per unit area is
  // Q(S) = rho_s (1 + a S)^-(nu + 1) / pi with S = X^2 + Y^2, a = beta / nu; its 1-D marginal is
  // m(z) = (rho_s / pi) B(1/2, nu + 1/2) a^-1/2 (1 + a z^2)^-(nu + 1/2), of total mass
  // rho_s / beta. With c_hat = sqrt(a) c:
  //   T(c) = (rho_s / pi) B(1/2, nu + 1/2) a^-3/2 tau(c_hat),
  //   tau(c_hat) = (1 + c_hat^2)^-(nu - 1/2) / (2 nu - 1) - c_hat P(c_hat),
  //   P(c_hat) = integral over z > c_hat of (1 + z^2)^-(nu + 1/2) dz = B(x; nu, 1/2) / 2,
  //   x = 1 / (1 + c_hat^2),  d tau / d c_hat = -P(c_hat).
  // (GGX, nu = 1: tau = sqrt(1 + c_hat^2) - c_hat.)
  mean_cosine_ = parameters.rho_s / beta;
  floor_ = 1e-9 * mean_cosine_;
  const double a = beta / nu;
  tail_scale_ = parameters.rho_s / kPi * std::exp(log_beta(0.5, nu + 0.5)) * std::pow(a, -1.5);
  const double half_complete = 0.5 * std::exp(log_beta(nu, 0.5));
  const double root_nu = std::sqrt(nu);
  const double step = 1.0 / (kTailNodes - 1);
  tail_.assign(kTailNodes, 0.0);
  tail_slope_.assign(kTailNodes, 0.0);
  // The last node is t = 1 (c infinite, tau = 0); the interval before it is linear.
  for (int j = 0; j + 1 < kTailNodes; ++j) {
    const double t = j * step;
    // t = sqrt(beta) c / (1 + sqrt(beta) c); c_hat = sqrt(a) c = sqrt(beta) c / sqrt(nu).
    const double scaled = t / (1.0 - t);
    const double c_hat = scaled / root_nu;
    const double x = 1.0 / (1.0 + c_hat * c_hat);
    // GGX: P(c_hat) = 1 - c_hat / sqrt(1 + c_hat^2), elementary (the table is then built in
    // microseconds, which the GGX refinement's many trial densities rely on).
    const double tail_mass = ggx_ ? 1.0 - c_hat * std::sqrt(x) : half_complete * regularized_incomplete_beta(nu, 0.5, x);
    tail_[j] = std::exp(-(nu - 0.5) * std::log1p(c_hat * c_hat)) / (2.0 * nu - 1.0) - c_hat * tail_mass;
    // d c_hat / d t = (1 + sqrt(beta) c)^2 / sqrt(nu).
    tail_slope_[j] = -tail_mass * (1.0 + scaled) * (1.0 + scaled) / root_nu * step;
  }
}

double ShadowingTable::closed_form_g(const Vec3& k) const {
  // Below the horizon (never asked by FittedBrdf) the horizon's value.
  const double kz = std::max(k.z, 0.0);
  // alpha_k sin theta_k; without the rotation for an isotropic lobe, so g is exactly
  // invariant under rotation about the normal.
  double along;
  if (isotropic_) {
    along = alpha_x_ * std::sqrt(k.x * k.x + k.y * k.y);
  } else {
    const double kx = k.x * cos_phi0_ + k.y * sin_phi0_;
    const double ky = -k.x * sin_phi0_ + k.y * cos_phi0_;
    const double ax = alpha_x_ * kx, ay = alpha_y_ * ky;
    along = std::sqrt(ax * ax + ay * ay);
  }
  if (ggx_) {
    // nu = 1: tau(c_hat) = sqrt(1 + c_hat^2) - c_hat, so g = <h.n> (k_z + sqrt(k_z^2 +
    // A^2 / beta)) / 2 -- Smith's GGX masking, exact (the table is kept for the exports).
    return std::max(0.5 * mean_cosine_ * (kz + std::sqrt(kz * kz + along * along * inverse_beta_)), floor_);
  }
  const double scaled_z = root_beta_ * kz;
  const double sum = along + scaled_z;
  if (!(sum > 0.0)) return floor_;
  const double u = scaled_z / sum * (kTailNodes - 1);
  const int i = std::min(static_cast<int>(u), kTailNodes - 2);
  const double w = u - i;
  double tau;
  if (i == kTailNodes - 2) {
    tau = tail_[i] * (1.0 - w);
  } else {
    const double w2 = w * w, w3 = w2 * w;
    tau = (2.0 * w3 - 3.0 * w2 + 1.0) * tail_[i] + (w3 - 2.0 * w2 + w) * tail_slope_[i] +
          (3.0 * w2 - 2.0 * w3) * tail_[i + 1] + (w3 - w2) * tail_slope_[i + 1];
  }
  return std::max(mean_cosine_ * kz + along * tail_scale_ * tau, floor_);
}

ShadowingTable::ShadowingTable(const MicrofacetDensity& density,
                               const ShadowingResolution& resolution)
    : theta_count_(resolution.table_theta), phi_count_(resolution.table_phi) {
  if (theta_count_ < 2 || phi_count_ < 2) {
    throw InvalidArgument("ShadowingTable: expected at least 2 x 2 table nodes");
  }
  isotropic_ = density.isotropic();
  const DensityParameters& parameters = density.parameters();
  if (parameters.form == DensityForm::elliptical && parameters.profile == ProfileShape::student_t &&
      parameters.profile_nu > 0.5) {
    build_closed_form(parameters);
    return;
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
  const bool isotropic = isotropic_;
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
  if (closed_form_) {
    // g is homogeneous of degree 1 in k; the table's g(k) is g(k / |k|).
    const double length = std::sqrt(k.dot(k));
    return length > 0.0 ? std::max(closed_form_g(k) / length, floor_) : floor_;
  }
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
  if (closed_form_) return closed_form_g(direction_from_spherical(std::clamp(theta, 0.0, kHalfPi), phi));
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
