// The observed distribution d over the half-vector domain (docs/method.md section 2, step 1): the
// specular residual of every sample, converted to a density estimate, averaged per cell of a
// tensor grid. Each cell keeps whether any sample fell into it (its "observed" flag).
//
//  separable form: cells over (theta_h, phi_h); theta_h on [0, pi/2] plus `padding` cells below
//                  0 (never observed: they let the EM's Gaussians extend across the pole without
//                  counting as false zeros), phi_h on [0, period) and periodic.
//  slope form:     cells over rotated slopes (x, y) = tan theta_h (cos, sin)(phi_h - phi0),
//                  sinh-graded (fine near the normal, coarse towards grazing) up to tan 85 deg;
//                  the value stored is q = p cos^3 theta_h (docs/method.md section 1).
//  disk form:      cells over the rotated projected disk (x, y) = sin theta_h (cos, sin)(...),
//                  sinh-graded over |x|, |y| <= 1; the value stored is p itself.
//  elliptical form: one axis only, zeta = sqrt(1 - (1 + s)^(-1/2)) with
//                  s = (x / alpha_x)^2 + (y / alpha_y)^2 over the rotated slopes, uniform cells
//                  on [-1, 1] (every sample is binned at +zeta and mirrored to -zeta) plus
//                  padding cells beyond +-1 (observed zeros: zeta = 1 is s = infinity); the b axis is a single periodic
//                  cell of unit width. The value stored is the profile
//                  u = p cos^4 theta_h pi alpha_x alpha_y (1 + s)^(3/2) (model/microfacet_density.h).
//
// The EM (em_fitter.h) works on the cell masses value * a_width * b_width.
#pragma once

#include <vector>

#include <Eigen/Core>

#include "fit/fit_options.h"
#include "math/conventions.h"

namespace brdfmap {

/// The tensor grid of d: cell centres and widths along the two axes (a = theta or x,
/// b = phi or y).
struct DistributionGrid {
  DensityForm form = DensityForm::separable;
  std::vector<double> a_nodes, a_widths;
  std::vector<double> b_nodes, b_widths;
  double b_period = 0.0;  ///< > 0: the b axis is periodic (separable phi)
  double phi0 = 0.0;      ///< slope-space rotation (radians)
  int a_padding = 0;      ///< separable: leading cells with theta < 0 (never observed)

  int a_count() const { return static_cast<int>(a_nodes.size()); }
  int b_count() const { return static_cast<int>(b_nodes.size()); }
  /// Flat cell index i * b_count + j of the cell holding the unit half vector h, or -1 when h
  /// is outside the grid (below the horizon, or steeper than the slope grid).
  int locate(const Vec3& h) const;
  /// Factor turning p(h) into the value stored on this grid: 1 (separable, disk),
  /// cos^3 theta_h (slope) or pi alpha_x alpha_y (1 + s)^(3/2) cos^4 theta_h (elliptical).
  double value_factor(const Vec3& h) const;
  /// locate and value_factor of every direction: the same numbers, with the elliptical form's
  /// rotation and s computed once per direction instead of in each.
  void place_all(const std::vector<Vec3>& directions, std::vector<int>& cells, std::vector<double>& factors) const;

  // Private layout of the axes, filled by the make_* functions.
  double a_step = 0.0;         ///< separable: theta step; slope: step of the sinh parameter
  double b_step = 0.0;         ///< separable: phi step; slope: step of the sinh parameter
  double slope_scale = 0.0;    ///< slope: x = slope_scale * sinh(t)
  double slope_t_max = 0.0;    ///< slope: t runs over [-t_max, t_max]
  double slope_extent = 0.0;   ///< slope / disk: |x|, |y| covered by the grid
  double alpha_x = 1.0;        ///< elliptical: slope scale along the rotated x axis
  double alpha_y = 1.0;        ///< elliptical: slope scale along the rotated y axis
};

/// Elliptical grid: 2 zeta_bins uniform cells over zeta in [-1, 1] plus zeta_bins / 8 padding
/// cells on each side, one periodic b cell. Throws InvalidArgument for zeta_bins < 2 or
/// non-positive scales.
DistributionGrid make_elliptical_grid(int zeta_bins, double phi0, double alpha_x, double alpha_y);

/// s = (x / alpha_x)^2 + (y / alpha_y)^2 of a unit half vector with h.z > 0, with x, y its
/// slopes rotated by phi0 (the elliptical form's coordinate is zeta(s), microfacet_density.h).
double elliptical_radius_squared(const Vec3& h, double phi0, double alpha_x, double alpha_y);

/// (theta_h, phi_h) grid: theta_bins cells on [0, pi/2] (plus theta_bins / 6 padding cells
/// below 0) by phi_bins cells on [0, phi_period).
DistributionGrid make_separable_grid(int theta_bins, int phi_bins, double phi_period);

/// Rotated slope grid: x_bins by y_bins sinh-graded cells covering |x|, |y| <= tan 85 deg.
DistributionGrid make_slope_grid(int x_bins, int y_bins, double phi0);

/// Rotated slope grid (form slope_space) or projected-disk grid (form projected_disk, covering
/// |x|, |y| <= 1), sinh-graded. Throws InvalidArgument for the separable form.
DistributionGrid make_rotated_grid(DensityForm form, int x_bins, int y_bins, double phi0);

/// d on its grid.
struct ObservedDistribution {
  DistributionGrid grid;
  Eigen::MatrixXd value;     ///< mean density estimate per cell, clamped to >= 0
  Eigen::MatrixXd observed;  ///< 1 where at least one sample fell into the cell, else 0
  Eigen::MatrixXd counts;    ///< number of samples per cell

  /// Cell masses value * a_width * b_width (what the EM fits).
  Eigen::MatrixXd mass() const;
  /// a_width * b_width per cell.
  Eigen::MatrixXd areas() const;
};

/// Bins per-sample density estimates: `cells[s]` from DistributionGrid::locate (-1 = skip),
/// `values[s]` the estimate of p(h) times value_factor. A cell's value is the mean of its
/// samples, clamped to >= 0 because noise and an over-estimated diffuse part make single
/// residuals negative while a density cannot be.
ObservedDistribution bin_distribution(const DistributionGrid& grid, const std::vector<int>& cells,
                                      const std::vector<double>& values);

/// Fills interior gaps: an unobserved cell with observed cells on both sides within `radius`
/// cells along one axis (the b axis wraps when periodic) gets the distance-weighted mean of the
/// two nearest ones and is then counted as observed. Such gaps come from the sampling pattern
/// being sparser than the grid, not from missing measurements; the hole beyond the data has
/// observed cells on one side only and stays unobserved. Used before every EM in every missing
/// mode (the elliptical form with an unlimited radius): the `prior` mode would count such a cell
/// as a zero, the `em` mode would let the mixture's shape, not the data, fill it.
ObservedDistribution fill_interior_gaps(const ObservedDistribution& d, int radius);

}  // namespace brdfmap
