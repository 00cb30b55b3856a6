// The observed distribution d(theta_h, phi_h) of a table next to the fitted density f on one
// plain (theta_h, phi_h) grid, for plots (the paper's Fig. 6-7). Pure numerics; the image
// layer draws it (core/image/plots.h).
//
// Grid: theta_bins equal cells on [0, pi/2] by phi_bins equal cells on [0, 2 pi), values at
// cell centres, theta-major (index i_theta * phi_bins + i_phi).
//
// f: the fitted microfacet density p(h) = rho_s u(theta_h) v(phi_h) (eq. 5; for a slope-space
// fit, its p(h)) evaluated at the cell centres.
//
// d: the fitter's final binning step (docs/method.md section 2, steps 1-3) redone with the fitted
// parameters: for every observed sample above the horizon,
//   d_s = sum_c (value_c - rho_d_c / pi) * 4 g(k1) g(k2) / (<h.n> sum_c F_c(k1 . h)),
// an estimate of p(h) on the same scale as f (the factor 4 g g / <h.n> scales with p). A cell's
// d is the mean over its samples, clamped to >= 0 (a density cannot be negative; noise and the
// diffuse estimate make single residuals negative); a cell without samples is unobserved.
// The channel sums run over R, G, B for a shared lobe; a per-channel fit (3 lobes) is shown
// through its green lobe and green channel.
#pragma once

#include <cstdint>
#include <vector>

#include "model/fitted_brdf.h"
#include "table/brdf_table.h"

namespace brdfmap {

/// Resolution of the plot grid.
struct DistributionViewOptions {
  int theta_bins = 45;  ///< cells on [0, pi/2] (2 degrees), 2..1000
  int phi_bins = 90;    ///< cells on [0, 2 pi) (4 degrees), 2..4000

  /// Throws InvalidArgument naming the field.
  void validate() const;
};

/// d and f on the plot grid (see the file comment).
struct DistributionView {
  std::vector<double> theta_h;              ///< cell centres (radians)
  std::vector<double> phi_h;                ///< cell centres (radians)
  std::vector<double> fitted;               ///< f per cell
  std::vector<double> observed;             ///< d per cell; empty without a table
  std::vector<std::uint8_t> observed_mask;  ///< 1 where a sample fell into the cell
  std::vector<std::size_t> sample_counts;   ///< samples per cell
  int lobe = 0;                             ///< the lobe shown (0, or 1 for per-channel fits)
};

/// Computes f and, when `table` is not null, d. Throws InvalidArgument for bad options.
DistributionView distribution_view(const FittedBrdf& fitted, const BrdfTable* table,
                                   const DistributionViewOptions& options = {});

}  // namespace brdfmap
