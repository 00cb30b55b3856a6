// R_s (Schlick, eq. 3) and rho_d per channel by weighted least squares, given the lobe shape.
//
// With the density fixed, every observed value is linear in (rho_d, R_s):
//   f = rho_d / pi + K (1 - c)^5 + R_s K (1 - (1 - c)^5),   K = p <h.n> / (4 g(k1) g(k2)).
// Step 3 of the paper's outer loop picks R_s from a grid of candidates (metals 0.5-0.9,
// dielectrics 0.02-0.2, or both for `auto`); here each candidate is scored by the weighted
// squared error with rho_d re-solved for it, then the unconstrained optimum refines it
// continuously. R_s may leave the candidate ranges when that lowers the error (the result says
// so); it is kept in [0, 10] (above 1 only for data brighter than a perfect mirror allows, e.g.
// a scaled table) and rho_d >= 0.
#pragma once

#include "fit/fit_options.h"

namespace brdfmap {

/// Accumulated weighted normal equations of the linear model above, for one channel.
class FresnelAccumulator {
 public:
  /// Adds one sample: measured value f, lobe factor K, Schlick term (1 - c)^5, weight.
  void add(double value, double lobe, double schlick_term, double weight);
  std::size_t count() const { return count_; }

  /// Weighted squared error of (rho_d, r_s).
  double error(double rho_d, double r_s) const;

  double s11 = 0, s12 = 0, s22 = 0, s1y = 0, s2y = 0, syy = 0;

 private:
  std::size_t count_ = 0;
};

/// Result of fit_fresnel_and_diffuse.
struct FresnelFit {
  double r_s = 0.04;
  double rho_d = 0.0;
  double error = 0.0;
  bool left_range = false;  ///< the continuous refinement left the candidate range(s)
};

/// Best (rho_d, R_s) for one channel; `fit_diffuse` false keeps rho_d = fixed_rho_d.
FresnelFit fit_fresnel_and_diffuse(const FresnelAccumulator& acc, FresnelRange range,
                                   bool fit_diffuse, double fixed_rho_d);

}  // namespace brdfmap
