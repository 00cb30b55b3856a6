// Binning of the specular residual onto the grid of the observed distribution.
#include "fit/observed_distribution.h"

#include <algorithm>
#include <cmath>

#include "math/errors.h"
#include "model/microfacet_density.h"

namespace brdfmap {

namespace {

// Slopes beyond tan 85 degrees carry no usable data: the sample's half vector is within 5
// degrees of the horizon, where every measured configuration is at grazing incidence.
const double kMaxSlope = std::tan(degrees_to_radians(85.0));
// x = scale * sinh(t): cells are ~scale * t_step wide at the normal (0.0085 slope units, half a
// degree, at 72 bins) and widen towards grazing, where densities are smooth.
constexpr double kSlopeScale = 0.05;
// The elliptical grid's lowest h.z: half vectors within 5 degrees of the horizon carry no usable
// data (see kMaxSlope). Computed once, not per located direction.
const double kMinEllipticalZ = std::cos(std::atan(kMaxSlope));

/// elliptical_radius_squared with the rotation's cosine c and sine sn given.
double radius_squared(const Vec3& h, double c, double sn, double alpha_x, double alpha_y) {
  const double x = (h.x * c + h.y * sn) / (h.z * alpha_x);
  const double y = (-h.x * sn + h.y * c) / (h.z * alpha_y);
  return x * x + y * y;
}

/// The elliptical grid's cell of a direction inside it, at its s = r2.
int elliptical_cell(const DistributionGrid& grid, double r2) {
  // The positive half: cells a_padding + half_bins ... (bin_distribution mirrors them).
  const int half_bins = (grid.a_count() - 2 * grid.a_padding) / 2;
  const int i = std::min(static_cast<int>(elliptical_coordinate(r2) / grid.a_step), half_bins - 1);
  return grid.a_padding + half_bins + i;
}

/// The elliptical grid's value factor of h at its s = r2.
double elliptical_factor(const DistributionGrid& grid, const Vec3& h, double r2) {
  const double cos2 = h.z * h.z;
  return kPi * grid.alpha_x * grid.alpha_y * elliptical_profile_factor(r2) * cos2 * cos2;
}

}  // namespace

double elliptical_radius_squared(const Vec3& h, double phi0, double alpha_x, double alpha_y) {
  return radius_squared(h, std::cos(phi0), std::sin(phi0), alpha_x, alpha_y);
}

int DistributionGrid::locate(const Vec3& h) const {
  if (h.z <= 0.0) return -1;
  if (form == DensityForm::elliptical) {
    if (h.z < kMinEllipticalZ) return -1;
    return elliptical_cell(*this, elliptical_radius_squared(h, phi0, alpha_x, alpha_y));
  }
  if (form == DensityForm::separable) {
    const Spherical s = spherical_from_direction(h);
    const int theta_bins = a_count() - a_padding;
    int i = static_cast<int>(s.theta / a_step);
    // theta == pi/2 exactly falls on the upper edge: keep it in the last cell.
    i = std::min(i, theta_bins - 1);
    int j = static_cast<int>(wrap_angle(s.phi, b_period) / b_step);
    j = std::min(j, b_count() - 1);
    return (i + a_padding) * b_count() + j;
  }
  const double c = std::cos(phi0);
  const double sn = std::sin(phi0);
  double x = h.x * c + h.y * sn;
  double y = -h.x * sn + h.y * c;
  if (form == DensityForm::slope_space) {
    x /= h.z;
    y /= h.z;
  }
  if (std::fabs(x) > slope_extent || std::fabs(y) > slope_extent) return -1;
  const int i = std::clamp(static_cast<int>((std::asinh(x / slope_scale) + slope_t_max) / a_step),
                           0, a_count() - 1);
  const int j = std::clamp(static_cast<int>((std::asinh(y / slope_scale) + slope_t_max) / b_step),
                           0, b_count() - 1);
  return i * b_count() + j;
}

double DistributionGrid::value_factor(const Vec3& h) const {
  if (form == DensityForm::slope_space) return h.z * h.z * h.z;
  if (form == DensityForm::elliptical) {
    return elliptical_factor(*this, h, elliptical_radius_squared(h, phi0, alpha_x, alpha_y));
  }
  return 1.0;
}

void DistributionGrid::place_all(const std::vector<Vec3>& directions, std::vector<int>& cells,
                                 std::vector<double>& factors) const {
  cells.resize(directions.size());
  factors.resize(directions.size());
  if (form != DensityForm::elliptical) {
    for (std::size_t j = 0; j < directions.size(); ++j) {
      cells[j] = locate(directions[j]);
      factors[j] = value_factor(directions[j]);
    }
    return;
  }
  const double c = std::cos(phi0), sn = std::sin(phi0);
  for (std::size_t j = 0; j < directions.size(); ++j) {
    const Vec3& h = directions[j];
    const double r2 = radius_squared(h, c, sn, alpha_x, alpha_y);
    cells[j] = h.z <= 0.0 || h.z < kMinEllipticalZ ? -1 : elliptical_cell(*this, r2);
    factors[j] = elliptical_factor(*this, h, r2);
  }
}

DistributionGrid make_elliptical_grid(int zeta_bins, double phi0, double alpha_x, double alpha_y) {
  if (zeta_bins < 2 || !(alpha_x > 0.0) || !(alpha_y > 0.0) || !std::isfinite(alpha_x) ||
      !std::isfinite(alpha_y)) {
    throw InvalidArgument("make_elliptical_grid: expected >= 2 bins and scales > 0");
  }
  DistributionGrid grid;
  grid.form = DensityForm::elliptical;
  grid.phi0 = phi0;
  grid.alpha_x = alpha_x;
  grid.alpha_y = alpha_y;
  grid.a_step = 1.0 / zeta_bins;
  // Padding beyond |zeta| = 1, where the profile is zero (bin_distribution marks it so).
  grid.a_padding = std::max(1, zeta_bins / 8);
  for (int i = -zeta_bins - grid.a_padding; i < zeta_bins + grid.a_padding; ++i) {
    grid.a_nodes.push_back((i + 0.5) * grid.a_step);
    grid.a_widths.push_back(grid.a_step);
  }
  // One periodic cell of unit width: the v mixture is flat on it (see em_fitter.h).
  grid.b_period = 1.0;
  grid.b_step = 1.0;
  grid.b_nodes = {0.5};
  grid.b_widths = {1.0};
  return grid;
}

DistributionGrid make_separable_grid(int theta_bins, int phi_bins, double phi_period) {
  if (theta_bins < 2 || phi_bins < 2 || !(phi_period > 0.0)) {
    throw InvalidArgument("make_separable_grid: expected >= 2 bins per axis and a period > 0");
  }
  DistributionGrid grid;
  grid.form = DensityForm::separable;
  grid.a_step = kHalfPi / theta_bins;
  grid.a_padding = std::max(1, theta_bins / 6);
  for (int i = -grid.a_padding; i < theta_bins; ++i) {
    grid.a_nodes.push_back((i + 0.5) * grid.a_step);
    grid.a_widths.push_back(grid.a_step);
  }
  grid.b_period = phi_period;
  grid.b_step = phi_period / phi_bins;
  for (int j = 0; j < phi_bins; ++j) {
    grid.b_nodes.push_back((j + 0.5) * grid.b_step);
    grid.b_widths.push_back(grid.b_step);
  }
  return grid;
}

DistributionGrid make_slope_grid(int x_bins, int y_bins, double phi0) {
  return make_rotated_grid(DensityForm::slope_space, x_bins, y_bins, phi0);
}

DistributionGrid make_rotated_grid(DensityForm form, int x_bins, int y_bins, double phi0) {
  if (x_bins < 2 || y_bins < 2) throw InvalidArgument("make_rotated_grid: expected >= 2 bins per axis");
  if (form == DensityForm::separable || form == DensityForm::elliptical) {
    throw InvalidArgument("make_rotated_grid: only for the slope and disk forms");
  }
  DistributionGrid grid;
  grid.form = form;
  grid.phi0 = phi0;
  grid.slope_scale = kSlopeScale;
  // The disk ends at |x| = 1 (the horizon); slopes end at tan 85 degrees.
  grid.slope_extent = form == DensityForm::slope_space ? kMaxSlope : 1.0;
  grid.slope_t_max = std::asinh(grid.slope_extent / kSlopeScale);
  auto fill = [&](int bins, double& step, std::vector<double>& nodes, std::vector<double>& widths) {
    step = 2.0 * grid.slope_t_max / bins;
    for (int i = 0; i < bins; ++i) {
      const double lo = kSlopeScale * std::sinh(-grid.slope_t_max + i * step);
      const double hi = kSlopeScale * std::sinh(-grid.slope_t_max + (i + 1) * step);
      nodes.push_back(kSlopeScale * std::sinh(-grid.slope_t_max + (i + 0.5) * step));
      widths.push_back(hi - lo);
    }
  };
  fill(x_bins, grid.a_step, grid.a_nodes, grid.a_widths);
  fill(y_bins, grid.b_step, grid.b_nodes, grid.b_widths);
  return grid;
}

Eigen::MatrixXd ObservedDistribution::areas() const {
  Eigen::MatrixXd out(grid.a_count(), grid.b_count());
  for (int i = 0; i < grid.a_count(); ++i) {
    for (int j = 0; j < grid.b_count(); ++j) out(i, j) = grid.a_widths[i] * grid.b_widths[j];
  }
  return out;
}

Eigen::MatrixXd ObservedDistribution::mass() const { return value.cwiseProduct(areas()); }

ObservedDistribution bin_distribution(const DistributionGrid& grid, const std::vector<int>& cells,
                                      const std::vector<double>& values) {
  if (cells.size() != values.size()) {
    throw InvalidArgument("bin_distribution: cells and values differ in length");
  }
  ObservedDistribution d;
  d.grid = grid;
  const int rows = grid.a_count();
  const int cols = grid.b_count();
  Eigen::MatrixXd sums = Eigen::MatrixXd::Zero(rows, cols);
  d.counts = Eigen::MatrixXd::Zero(rows, cols);
  for (std::size_t s = 0; s < cells.size(); ++s) {
    const int cell = cells[s];
    if (cell < 0 || !std::isfinite(values[s])) continue;
    sums(cell / cols, cell % cols) += values[s];
    d.counts(cell / cols, cell % cols) += 1.0;
    if (grid.form == DensityForm::elliptical) {
      // The profile is even in zeta: every sample also lands in the mirrored cell.
      const int mirror = rows - 1 - cell / cols;
      sums(mirror, 0) += values[s];
      d.counts(mirror, 0) += 1.0;
    }
  }
  d.value = Eigen::MatrixXd::Zero(rows, cols);
  d.observed = Eigen::MatrixXd::Zero(rows, cols);
  if (grid.form == DensityForm::elliptical) {
    // Beyond |zeta| = 1 the profile is known: zero (zeta = 1 is s = infinity, and every density
    // with a finite mean cosine has u -> 0 there). Counted as observed zeros, they keep the
    // mixture's Gaussians from spilling mass past the horizon, which would otherwise lift the
    // lobe's far tail -- and with it g(k) near grazing.
    for (int i = 0; i < grid.a_padding; ++i) {
      d.observed(i, 0) = 1.0;
      d.observed(rows - 1 - i, 0) = 1.0;
    }
  }
  for (int i = 0; i < rows; ++i) {
    for (int j = 0; j < cols; ++j) {
      if (d.counts(i, j) > 0.0) {
        d.observed(i, j) = 1.0;
        d.value(i, j) = std::max(0.0, sums(i, j) / d.counts(i, j));
      }
    }
  }
  return d;
}

ObservedDistribution fill_interior_gaps(const ObservedDistribution& d, int radius) {
  ObservedDistribution out = d;
  const int rows = d.grid.a_count();
  const int cols = d.grid.b_count();
  const bool periodic = d.grid.b_period > 0.0;
  for (int i = 0; i < rows; ++i) {
    for (int j = 0; j < cols; ++j) {
      if (d.observed(i, j) > 0.0) continue;
      double best_value = 0.0;
      int best_span = radius * 2 + 1;
      // Along a: nearest observed cell below and above within the radius.
      int lo = -1, hi = -1;
      for (int r = 1; r <= radius && lo < 0; ++r) if (i - r >= 0 && d.observed(i - r, j) > 0.0) lo = r;
      for (int r = 1; r <= radius && hi < 0; ++r) if (i + r < rows && d.observed(i + r, j) > 0.0) hi = r;
      if (lo > 0 && hi > 0) {
        best_span = lo + hi;
        best_value = (d.value(i - lo, j) * hi + d.value(i + hi, j) * lo) / (lo + hi);
      }
      // Along b (wrapping when periodic).
      auto column = [&](int jj) { return periodic ? (jj % cols + cols) % cols : jj; };
      lo = hi = -1;
      for (int r = 1; r <= radius && lo < 0; ++r) {
        const int jj = column(j - r);
        if (jj >= 0 && d.observed(i, jj) > 0.0) lo = r;
      }
      for (int r = 1; r <= radius && hi < 0; ++r) {
        const int jj = column(j + r);
        if (jj < cols && d.observed(i, jj) > 0.0) hi = r;
      }
      if (lo > 0 && hi > 0 && lo + hi < best_span) {
        best_span = lo + hi;
        best_value = (d.value(i, column(j - lo)) * hi + d.value(i, column(j + hi)) * lo) / (lo + hi);
      }
      if (best_span <= 2 * radius) {
        out.value(i, j) = best_value;
        out.observed(i, j) = 1.0;
      }
    }
  }
  return out;
}

}  // namespace brdfmap
