// The normalisers of the Ashikhmin-Shirley model for one microfacet density p:
//
//   <h.n> = integral over the hemisphere of (h.n) p(h) dw_h                   (eq. 2)
//   g(k)  = integral over h.k > 0 of (h.k) p(h) dw_h                          (eq. 4)
//
// Two ways, chosen by the density:
//
// * The closed-form profile (elliptical, Student-t with nu > 1/2): g in closed form up to one
//   tabulated function of one variable. In slope space (h.k) p(h) dw_h = q(x, y) (cos theta_k +
//   x' sin theta_k)+ dx dy, with q = p cos^4 theta_h the facet mass per unit slope area and x'
//   the slope along k's azimuth, so g depends on q only through its 1-D marginal m along that
//   azimuth. For an elliptical q the marginal is one standard marginal scaled by
//   alpha_k = sqrt(a_x^2 cos^2 + a_y^2 sin^2) of k's rotated azimuth, and
//
//     g(k) = <h.n> cos theta_k + alpha_k sin theta_k T(c),  c = cot theta_k / alpha_k,
//     T(c) = integral over z > c of (z - c) m(z) dz,
//
//   which is Smith's g = <h.n> cos theta_k (1 + Lambda) with Lambda = T(c) / (c <h.n>). For
//   the Student-t q = rho_s (1 + beta s / nu)^-(nu + 1) / pi the marginal is a 1-D Student-t
//   and T is elementary but for an incomplete beta function (math/incomplete_beta.h),
//   tabulated once per density over t = c sqrt(beta) / (1 + c sqrt(beta)) with its exact
//   derivative (cubic Hermite, 1025 nodes: ~1e-10 relative). <h.n> = rho_s / beta exactly.
//   GGX (nu = 1) gives exactly Smith's GGX masking, g = <h.n> (cos theta_k + sqrt(cos^2
//   theta_k + alpha_k^2 sin^2 theta_k / beta)) / 2, which g() then evaluates as written (no
//   table), so a GGX truth is reproduced to rounding. With nu <= 1/2 the mean slope is infinite and so is g (no finite projected
//   area); such a density (the fitter does not produce one) takes the quadrature below.
//
// * Every other density: both by quadrature (math/quadrature.h). g is smooth in k even for a
//   sharp p, so it is tabulated over (theta_k, phi_k) and interpolated bilinearly. The theta
//   nodes are dense at the horizon: theta_i = pi/2 (1 - (1 - i / (n - 1))^2), from 4 degrees
//   apart at the normal to 0.04 degrees at the horizon. Away from the horizon g is smooth
//   (for the elliptical form, symmetric under h_xy -> -h_xy, it is almost exactly
//   <h.n> cos theta_k while no facet of the lobe faces away from k); only the band where the
//   plane h.k = 0 cuts into the lobe changes fast, and there 2-degree nodes were too coarse: a
//   GGX lobe of roughness 0.12 was still 0.8 % off (relative RMS) beyond 75 degrees, 0.07 %
//   with these nodes (the same 46 of them).
//
// `direct_g` integrates g afresh by quadrature (the reference both are tested against).
// Note g(n) = <h.n>.
#pragma once

#include <vector>

#include "math/conventions.h"
#include "math/quadrature.h"
#include "model/microfacet_density.h"

namespace brdfmap {

/// Resolutions of the shadowing table and of its quadrature.
struct ShadowingResolution {
  int table_theta = 46;       ///< theta_k nodes on [0, pi/2], dense at the horizon (see above)
  int table_phi = 48;         ///< phi_k nodes on [0, 2 pi) (7.5 degree steps)
  int quadrature_theta = 64;  ///< rings of the half-vector quadrature (graded to the pole)
  int quadrature_phi = 64;    ///< azimuths of the half-vector quadrature
};

/// Tabulated g(k) and <h.n> of one density. Immutable after construction, thread-safe.
class ShadowingTable {
 public:
  ShadowingTable(const MicrofacetDensity& density, const ShadowingResolution& resolution = {});

  /// <h.n> (eq. 2).
  double mean_cosine() const { return mean_cosine_; }
  /// g(k) (eq. 4) for a direction above the horizon, never below floor() (see there); k need
  /// not be unit. Closed form: a square root and a cubic on the T table. Otherwise bilinear
  /// interpolation, g_at(spherical_from_direction(k)) within ~1e-9 relative (angles from
  /// fast_atan2). The renderer calls it once per pixel and light.
  double g(const Vec3& k) const;
  /// g at a direction given by its angles (theta in [0, pi/2], phi in [0, 2 pi)); the same
  /// value as g(k) (the table: without the acos/atan2).
  double g_at(double theta, double phi) const;
  /// True when g comes from the closed form (see above), not from the (theta, phi) table.
  bool closed_form() const { return closed_form_; }
  /// The closed form's constants (closed_form() only): g(k) for a unit k is
  /// <h.n> k_z + A tail_scale() tau(t), A = |(a_x k_x', a_y k_y')| over k's components rotated
  /// by phi0, t = root_beta() k_z / (A + root_beta() k_z), tau the cubic Hermite interpolation of
  /// tail() with slopes tail_slope() (already times the node spacing) on the nodes
  /// t_j = j / (tail().size() - 1), linear in the last interval (for exports that evaluate g
  /// themselves: the BRDF Explorer shader).
  const std::vector<double>& tail() const { return tail_; }
  const std::vector<double>& tail_slope() const { return tail_slope_; }
  double tail_scale() const { return tail_scale_; }
  double root_beta() const { return root_beta_; }
  /// Lower bound applied to every g: 1e-9 <h.n>. g only vanishes for a direction on the
  /// horizon with a density concentrated at the normal; the floor keeps 1 / (g(k1) g(k2))
  /// finite there without touching any value a reflection above the horizon produces.
  double floor() const { return floor_; }

  /// g(k) by direct quadrature with `nodes` (the reference evaluation).
  static double direct_g(const MicrofacetDensity& density, const std::vector<QuadratureNode>& nodes,
                         const Vec3& k);

 private:
  /// The bilinear interpolation for theta in [0, pi/2] (larger is clamped) and phi already
  /// wrapped to [0, 2 pi).
  double interpolate(double theta, double wrapped_phi) const;
  /// theta of node i.
  double node_theta(int i) const;
  /// Builds the closed form's T table (see above) for a Student-t elliptical density.
  void build_closed_form(const DensityParameters& parameters);
  /// The closed form's g for a unit k.
  double closed_form_g(const Vec3& k) const;

  int theta_count_ = 0;
  int phi_count_ = 0;
  double node_step_ = 0.0;   ///< 1 / (theta_count - 1)
  std::vector<double> node_thetas_;    ///< theta of every node
  std::vector<double> inverse_widths_; ///< 1 / (theta_{i+1} - theta_i)
  double phi_step_ = 0.0;    ///< 2 pi / phi_count
  double mean_cosine_ = 0.0;
  double floor_ = 0.0;
  bool isotropic_ = false;  ///< every row is constant in phi (an isotropic density)
  std::vector<double> values_;  ///< [i_theta * phi_count + i_phi]

  // The closed form (closed_form_ true): g = <h.n> k_z + A tail_scale_ tau(t) with
  // A = |(a_x k_x', a_y k_y')| over k's rotated components and t = sqrt(beta) k_z /
  // (A + sqrt(beta) k_z); tau is T in units of the standard marginal.
  bool closed_form_ = false;
  double cos_phi0_ = 1.0, sin_phi0_ = 0.0;
  double alpha_x_ = 1.0, alpha_y_ = 1.0;
  double inverse_beta_ = 1.0;
  bool ggx_ = false;  ///< nu = 1 (is_ggx_profile): g is elementary, the T table is not read
  double root_beta_ = 1.0;
  double tail_scale_ = 0.0;
  std::vector<double> tail_;        ///< tau at t_j = j / (n - 1)
  std::vector<double> tail_slope_;  ///< d tau / d t at t_j, times the node spacing
};

}  // namespace brdfmap
