// The piecewise-bilinear 2-D distribution of the RGL tensor files (Dupuy and Jakob 2018),
// conditioned on parameters: the interpolation and warping Mitsuba 3's Marginal2D (continuous
// variant) and pbrt-v4's PiecewiseLinear2D apply to the ndf, sigma, vndf, luminance and
// spectra fields of a .bsdf file, written here from that description.
//
// A field of shape [p_0, ..., p_{D-1}, ny, nx] holds one nx x ny grid (x fastest) per
// combination of parameter nodes. A grid is a function on the unit square, bilinear between
// nodes at x = i / (nx - 1), y = j / (ny - 1). Between parameter nodes every quantity (values,
// cumulative sums) is interpolated linearly, parameters outside their node range are clamped.
//
// As a distribution (normalized = true) each grid is scaled to integrate to 1 over the unit
// square; its sampling map goes from a uniform point to (x, y) through the marginal in y
// (of the row integrals, linear between rows) then the conditional in x (linear between
// columns): `sample` is that map, `invert` its inverse, both returning the density at (x, y).
#pragma once

#include <array>
#include <cstddef>
#include <vector>

namespace brdfmap {

/// A point of the unit square.
using UnitPoint = std::array<double, 2>;

class ParametricWarp2D {
 public:
  ParametricWarp2D() = default;
  /// `values`: one nx x ny grid per parameter combination, in the field's order (the last
  /// parameter fastest, then y, then x fastest). `parameters[d]`: the strictly increasing node
  /// values of parameter d. `normalized`: scale each grid to integrate to 1. `sampling`:
  /// build the cumulative sums `sample` and `invert` need. Throws InvalidArgument when the
  /// sizes do not match or nx, ny < 2.
  ParametricWarp2D(std::vector<double> values, std::size_t nx, std::size_t ny,
                   std::vector<std::vector<double>> parameters, bool normalized, bool sampling);

  /// The (bilinear, parameter-interpolated) value at `position`, clamped to the unit square.
  double eval(UnitPoint position, const std::vector<double>& parameters) const;
  /// The uniform point the sampling map takes to `position`, and the density there.
  std::pair<UnitPoint, double> invert(UnitPoint position,
                                      const std::vector<double>& parameters) const;
  /// The sampling map: the position of uniform point `u`, and the density there.
  std::pair<UnitPoint, double> sample(UnitPoint u, const std::vector<double>& parameters) const;

  std::size_t nx() const { return nx_; }
  std::size_t ny() const { return ny_; }

 private:
  /// A parameter-space corner: the grid index it adds and its interpolation weight.
  struct Corner {
    std::size_t slice = 0;
    double weight = 1.0;
  };
  std::vector<Corner> corners(const std::vector<double>& parameters) const;
  static double lookup(const std::vector<double>& table, std::size_t slice_size,
                       const std::vector<Corner>& at, std::size_t index);
  void build_sums(bool normalized);

  std::size_t nx_ = 0, ny_ = 0, slices_ = 0;
  std::vector<std::vector<double>> parameters_;
  std::vector<std::size_t> strides_;
  std::vector<double> data_;
  /// Per grid: ny rows of nx - 1 running sums along x (conditional), ny - 1 along y (marginal).
  std::vector<double> conditional_;
  std::vector<double> marginal_;
};

}  // namespace brdfmap
