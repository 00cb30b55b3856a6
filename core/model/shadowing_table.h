// The normalisers of the Ashikhmin-Shirley model for one microfacet density p:
//
//   <h.n> = integral over the hemisphere of (h.n) p(h) dw_h                   (eq. 2)
//   g(k)  = integral over h.k > 0 of (h.k) p(h) dw_h                          (eq. 4)
//
// both by quadrature (math/quadrature.h). g is smooth in k even for a sharp p, so it is
// tabulated over (theta_k, phi_k) and interpolated bilinearly; `direct_g` integrates it afresh
// (the reference the table is tested against). Note g(n) = <h.n>.
//
// The theta nodes are dense at the horizon: theta_i = pi/2 (1 - (1 - i / (n - 1))^2), from
// 4 degrees apart at the normal to 0.04 degrees at the horizon. Away from the horizon g is
// smooth (for the elliptical form, symmetric under h_xy -> -h_xy, it is exactly
// <h.n> cos theta_k while no facet of the lobe faces away from k); only the band where the
// plane h.k = 0 cuts into the lobe changes fast, and there 2-degree nodes were too coarse: a
// GGX lobe of roughness 0.12 fitted exactly was still 0.8 % off (relative RMS) beyond 75
// degrees, 0.07 % with these nodes (the same 46 of them).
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
  /// g(k) (eq. 4) by bilinear interpolation, never below floor() (see there); k need not be
  /// unit. g_at(spherical_from_direction(k)) within ~1e-9 relative (angles from fast_atan2):
  /// the renderer calls it once per pixel and light.
  double g(const Vec3& k) const;
  /// g at a direction given by its angles (theta in [0, pi/2], phi in [0, 2 pi)); the same
  /// interpolation as g(k) without the acos/atan2.
  double g_at(double theta, double phi) const;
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
};

}  // namespace brdfmap
