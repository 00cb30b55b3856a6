// Baseline 2 (issue 6): a non-parametric tabulated microfacet density extracted iteratively
// from the data with no prior, after Ngan, Durand and Matusik 2005 and the power iteration of
// Dupuy et al. 2015, inside the same Ashikhmin-Shirley model as brdfmap (docs/method.md eq. 1):
//
//   f_c(k1, k2) = rho_d_c / pi + k_s_c * p(h) <h.n> F(k1 . h) / (4 g(k1) g(k2))
//
// p is a table over (theta_h, phi_h) nodes, read by bilinear interpolation (phi periodic);
// g (eq. 4) and <h.n> (eq. 2) are integrated from the table itself, so the shadowing
// normalisation is the one brdfmap uses. Extraction (per candidate Schlick r0 on a grid):
//   p <- uniform; repeat: tabulate g from p; for every observed sample form
//   (f_mean - rho_d_mean / pi) * 4 g(k1) g(k2) / (<h.n> F) and splat it onto the 4 nodes around
//   its half vector with bilinear weights; p <- weighted node averages, clamped at 0, normalised
//   to <h.n> = 1.
// A node no sample reaches is filled from its neighbours along phi (or from the rings above and
// below) only when it lies inside the observed theta_h range; beyond the largest observed
// theta_h the density stays zero: there is no prior, the missing region is empty. With the
// shape fixed, rho_d_c and k_s_c are refitted per channel by non-negative least squares on
// cosine-weighted values; the r0 with the lowest cost wins and a second pass re-extracts p with
// the refitted diffuse albedo. The initial diffuse albedo is pi times the 10th percentile of the
// observed values per channel.
#pragma once

#include <memory>
#include <vector>

#include "table/brdf_function.h"
#include "table/brdf_table.h"

namespace brdfmap::bench {

/// Options of fit_tabulated_ndf. Defaults are the ones the benchmark suite uses.
struct TabulatedNdfOptions {
  int theta_nodes = 37;       ///< nodes over theta_h in [0, pi/2] (37 = 2.5 deg spacing)
  int phi_nodes = 48;         ///< nodes over phi_h in [0, 2 pi) (48 = 7.5 deg spacing)
  int iterations = 12;        ///< power iterations per r0 candidate
  int shadowing_theta = 46;   ///< nodes of the g(theta_k, phi_k) table over [0, pi/2]
  int shadowing_phi = 48;     ///< nodes of the g table over [0, 2 pi)
  std::vector<double> r0_grid{0.02, 0.05, 0.1, 0.2, 0.4, 0.6, 0.8, 0.95};
};

/// The fitted tabulated model.
struct TabulatedNdfModel {
  int theta_nodes = 0;
  int phi_nodes = 0;
  std::vector<double> density;    ///< p at node (i_theta * phi_nodes + i_phi); <h.n> = 1
  int shadowing_theta = 0;
  int shadowing_phi = 0;
  std::vector<double> shadowing;  ///< g at node (i_theta * shadowing_phi + i_phi)
  double mean_cosine = 1.0;       ///< <h.n>
  Rgb rho_d{0.0, 0.0, 0.0};
  Rgb k_s{1.0, 1.0, 1.0};
  double r0 = 0.04;
  double max_observed_theta_h = 0.0;  ///< radians; the density is zero beyond it

  /// Bilinear p(theta_h, phi_h).
  double density_at(double theta_h, double phi_h) const;
  /// Bilinear g(theta_k, phi_k).
  double shadowing_at(double theta_k, double phi_k) const;
  /// Free parameters: the density nodes plus rho_d, k_s and r0.
  int parameter_count() const { return theta_nodes * phi_nodes + 7; }
};

/// The tabulated model as a BrdfFunction.
class TabulatedNdfBrdf final : public BrdfFunction {
 public:
  explicit TabulatedNdfBrdf(TabulatedNdfModel model) : model_(std::move(model)) {}
  /// Zero for directions on or below the horizon.
  std::optional<Rgb> evaluate(const Vec3& k1, const Vec3& k2) const override;
  const TabulatedNdfModel& model() const { return model_; }

 private:
  TabulatedNdfModel model_;
};

/// Extracts the tabulated density from the observed samples of `table`.
/// Throws InvalidArgument for options out of range or a table without observed samples.
TabulatedNdfModel fit_tabulated_ndf(const BrdfTable& table, const TabulatedNdfOptions& options = {});

}  // namespace brdfmap::bench
