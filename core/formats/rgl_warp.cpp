#include "formats/rgl_warp.h"

#include <algorithm>
#include <cmath>

#include "math/errors.h"

namespace brdfmap {
namespace {

double lerp(double a, double b, double t) { return a + (b - a) * t; }

/// The cell of a unit coordinate on n nodes, and the fraction inside it.
std::pair<std::size_t, double> cell_of(double u, std::size_t n) {
  const double scaled = std::clamp(u, 0.0, 1.0) * static_cast<double>(n - 1);
  const std::size_t cell = std::min(static_cast<std::size_t>(scaled), n - 2);
  return {cell, scaled - static_cast<double>(cell)};
}

/// The fraction t in [0, 1] of a cell of width `width` with density linear from v0 to v1
/// whose integral from 0 to t is `mass` (the inverse of integral_in_segment).
double sample_segment(double mass, double width, double v0, double v1) {
  // Why the tolerance: for a nearly constant density the quadratic loses its precision.
  const bool linear = std::abs(v0 - v1) > 1e-4 * (v0 + v1);
  const double scaled = mass * 2.0 / width;
  if (!linear) return (v0 + v1) != 0.0 ? scaled / (v0 + v1) : scaled;
  return (v0 - std::sqrt(std::max(0.0, v0 * v0 + scaled * (v1 - v0)))) / (v0 - v1);
}

/// Integral of a density linear from v0 to v1 over a cell of width `width`, from 0 to t.
double integral_in_segment(double t, double width, double v0, double v1) {
  return t * lerp(v0, v1, 0.5 * t) * width;
}

}  // namespace

ParametricWarp2D::ParametricWarp2D(std::vector<double> values, std::size_t nx, std::size_t ny,
                                   std::vector<std::vector<double>> parameters, bool normalized,
                                   bool sampling)
    : nx_(nx), ny_(ny), parameters_(std::move(parameters)), data_(std::move(values)) {
  if (nx < 2 || ny < 2) throw InvalidArgument("a tensor grid needs at least 2 x 2 nodes");
  slices_ = 1;
  strides_.assign(parameters_.size(), 0);
  for (std::size_t d = parameters_.size(); d-- > 0;) {
    if (parameters_[d].empty()) throw InvalidArgument("a tensor parameter has no nodes");
    // A parameter with one node contributes no interpolation (stride 0, weight 1).
    strides_[d] = parameters_[d].size() > 1 ? slices_ : 0;
    slices_ *= parameters_[d].size();
  }
  if (data_.size() != slices_ * nx_ * ny_) {
    throw InvalidArgument("tensor grid values do not match its shape");
  }
  if (sampling) {
    build_sums(normalized);
  } else if (normalized) {
    for (std::size_t s = 0; s < slices_; ++s) {
      double sum = 0.0;
      const double* grid = data_.data() + s * nx_ * ny_;
      for (std::size_t y = 0; y + 1 < ny_; ++y) {
        for (std::size_t x = 0; x + 1 < nx_; ++x) {
          const std::size_t i = y * nx_ + x;
          sum += grid[i] + grid[i + 1] + grid[i + nx_] + grid[i + nx_ + 1];
        }
      }
      const double scale = (nx_ - 1) * (ny_ - 1) * 4.0 / sum;
      for (std::size_t i = 0; i < nx_ * ny_; ++i) data_[s * nx_ * ny_ + i] *= scale;
    }
  }
}

void ParametricWarp2D::build_sums(bool normalized) {
  const double half_dx = 0.5 / static_cast<double>(nx_ - 1);
  const double half_dy = 0.5 / static_cast<double>(ny_ - 1);
  conditional_.assign(slices_ * ny_ * (nx_ - 1), 0.0);
  marginal_.assign(slices_ * (ny_ - 1), 0.0);
  std::vector<double> row_total(ny_);
  for (std::size_t s = 0; s < slices_; ++s) {
    double* grid = data_.data() + s * nx_ * ny_;
    double* conditional = conditional_.data() + s * ny_ * (nx_ - 1);
    double* marginal = marginal_.data() + s * (ny_ - 1);
    for (std::size_t y = 0; y < ny_; ++y) {
      double sum = 0.0;
      for (std::size_t x = 0; x + 1 < nx_; ++x) {
        sum += half_dx * (grid[y * nx_ + x] + grid[y * nx_ + x + 1]);
        conditional[y * (nx_ - 1) + x] = sum;
      }
      row_total[y] = sum;
    }
    double sum = 0.0;
    for (std::size_t y = 0; y + 1 < ny_; ++y) {
      sum += half_dy * (row_total[y] + row_total[y + 1]);
      marginal[y] = sum;
    }
    // Why the guard: an all-zero grid (a direction with no reflection) stays zero rather
    // than becoming NaN; its density is then 0 everywhere.
    const double scale = (normalized && sum > 0.0) ? 1.0 / sum : 1.0;
    for (std::size_t i = 0; i < nx_ * ny_; ++i) grid[i] *= scale;
    for (std::size_t i = 0; i < ny_ * (nx_ - 1); ++i) conditional[i] *= scale;
    for (std::size_t i = 0; i + 1 < ny_; ++i) marginal[i] *= scale;
  }
}

std::vector<ParametricWarp2D::Corner> ParametricWarp2D::corners(
    const std::vector<double>& parameters) const {
  std::vector<Corner> out{Corner{}};
  for (std::size_t d = 0; d < parameters_.size(); ++d) {
    const std::vector<double>& nodes = parameters_[d];
    if (nodes.size() == 1) continue;
    const double p = d < parameters.size() ? parameters[d] : nodes.front();
    // The last node below p (clamped to a valid interval), as the loaders find it.
    std::size_t i = static_cast<std::size_t>(
        std::lower_bound(nodes.begin(), nodes.end(), p) - nodes.begin());
    i = std::min(i == 0 ? 0 : i - 1, nodes.size() - 2);
    const double t = std::clamp((p - nodes[i]) / (nodes[i + 1] - nodes[i]), 0.0, 1.0);
    std::vector<Corner> next;
    next.reserve(out.size() * 2);
    for (const Corner& c : out) {
      next.push_back({c.slice + strides_[d] * i, c.weight * (1.0 - t)});
      next.push_back({c.slice + strides_[d] * (i + 1), c.weight * t});
    }
    out = std::move(next);
  }
  return out;
}

double ParametricWarp2D::lookup(const std::vector<double>& table, std::size_t slice_size,
                                const std::vector<Corner>& at, std::size_t index) {
  double value = 0.0;
  for (const Corner& c : at) value += c.weight * table[c.slice * slice_size + index];
  return value;
}

double ParametricWarp2D::eval(UnitPoint position, const std::vector<double>& parameters) const {
  const std::vector<Corner> at = corners(parameters);
  const auto [cx, fx] = cell_of(position[0], nx_);
  const auto [cy, fy] = cell_of(position[1], ny_);
  const std::size_t i = cy * nx_ + cx, n = nx_ * ny_;
  const double v00 = lookup(data_, n, at, i), v10 = lookup(data_, n, at, i + 1);
  const double v01 = lookup(data_, n, at, i + nx_), v11 = lookup(data_, n, at, i + nx_ + 1);
  return lerp(lerp(v00, v10, fx), lerp(v01, v11, fx), fy);
}

std::pair<UnitPoint, double> ParametricWarp2D::invert(UnitPoint position,
                                                      const std::vector<double>& parameters) const {
  const std::vector<Corner> at = corners(parameters);
  const std::size_t n = nx_ * ny_, n_cond = ny_ * (nx_ - 1), n_marg = ny_ - 1;
  const auto [cx, fx] = cell_of(position[0], nx_);
  const auto [cy, fy_binding] = cell_of(position[1], ny_);
  // A plain copy: a lambda may not capture a structured binding before C++20 (clang 14).
  const double fy = fy_binding;
  const std::size_t i = cy * nx_ + cx;
  const double v00 = lookup(data_, n, at, i), v10 = lookup(data_, n, at, i + 1);
  const double v01 = lookup(data_, n, at, i + nx_), v11 = lookup(data_, n, at, i + nx_ + 1);
  const double c0 = lerp(v00, v01, fy), c1 = lerp(v10, v11, fy);
  const double density = lerp(c0, c1, fx);
  const std::size_t row = cy * (nx_ - 1);
  const auto conditional = [&](std::size_t col) {
    return lerp(lookup(conditional_, n_cond, at, row + col),
                lookup(conditional_, n_cond, at, row + (nx_ - 1) + col), fy);
  };
  double x = integral_in_segment(fx, 1.0 / (nx_ - 1), c0, c1);
  if (cx > 0) x += conditional(cx - 1);
  const double r0 = lookup(conditional_, n_cond, at, row + nx_ - 2);
  const double r1 = lookup(conditional_, n_cond, at, row + 2 * (nx_ - 1) - 1);
  const double row_total = lerp(r0, r1, fy);
  x = row_total > 0.0 ? x / row_total : 0.0;
  double y = integral_in_segment(fy, 1.0 / (ny_ - 1), r0, r1);
  if (cy > 0) y += lookup(marginal_, n_marg, at, cy - 1);
  const double total = lookup(marginal_, n_marg, at, n_marg - 1);
  y = total > 0.0 ? y / total : 0.0;
  return {{x, y}, density};
}

std::pair<UnitPoint, double> ParametricWarp2D::sample(UnitPoint u,
                                                      const std::vector<double>& parameters) const {
  const std::vector<Corner> at = corners(parameters);
  const std::size_t n = nx_ * ny_, n_cond = ny_ * (nx_ - 1), n_marg = ny_ - 1;
  // Why the clamp: 0 and 1 exactly would land on a degenerate cell boundary.
  double ux = std::clamp(u[0], 1e-12, 1.0 - 1e-12), uy = std::clamp(u[1], 1e-12, 1.0 - 1e-12);
  uy *= lookup(marginal_, n_marg, at, n_marg - 1);
  std::size_t cy = 0;
  while (cy + 1 < n_marg && lookup(marginal_, n_marg, at, cy) < uy) ++cy;
  if (cy > 0) uy -= lookup(marginal_, n_marg, at, cy - 1);
  const std::size_t row = cy * (nx_ - 1);
  const double r0 = lookup(conditional_, n_cond, at, row + nx_ - 2);
  const double r1 = lookup(conditional_, n_cond, at, row + 2 * (nx_ - 1) - 1);
  const double fy = std::clamp(sample_segment(uy, 1.0 / (ny_ - 1), r0, r1), 0.0, 1.0);
  ux *= lerp(r0, r1, fy);
  const auto conditional = [&](std::size_t col) {
    return lerp(lookup(conditional_, n_cond, at, row + col),
                lookup(conditional_, n_cond, at, row + (nx_ - 1) + col), fy);
  };
  std::size_t cx = 0;
  while (cx + 2 < nx_ && conditional(cx) < ux) ++cx;
  if (cx > 0) ux -= conditional(cx - 1);
  const std::size_t i = cy * nx_ + cx;
  const double v00 = lookup(data_, n, at, i), v10 = lookup(data_, n, at, i + 1);
  const double v01 = lookup(data_, n, at, i + nx_), v11 = lookup(data_, n, at, i + nx_ + 1);
  const double c0 = lerp(v00, v01, fy), c1 = lerp(v10, v11, fy);
  const double fx = std::clamp(sample_segment(ux, 1.0 / (nx_ - 1), c0, c1), 0.0, 1.0);
  return {{(cx + fx) / (nx_ - 1), (cy + fy) / (ny_ - 1)}, lerp(c0, c1, fx)};
}

}  // namespace brdfmap
