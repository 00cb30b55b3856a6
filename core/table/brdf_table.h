// BrdfTable: measured or synthetic BRDF samples with an explicit notion of "missing".
// Angles in radians, directions per core/math/conventions.h.
#pragma once

#include <cstddef>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "math/conventions.h"

namespace brdfmap {

/// One measurement f_r(k1(theta_i, phi_i), k2(theta_o, phi_o)) per channel.
/// A missing sample (absent from the source, NaN, or marked missing by the format) keeps its
/// directions, has `missing == true`, and its values are NaN.
struct BrdfSample {
  double theta_i = 0.0;
  double phi_i = 0.0;
  double theta_o = 0.0;
  double phi_o = 0.0;
  Rgb value{0.0, 0.0, 0.0};
  bool missing = false;
};

/// Axis values (radians, strictly increasing) of a regular 4-D grid.
/// Sample order when a table is gridded: phi_o fastest, then theta_o, phi_i, theta_i
/// (the UTIA layout): index = ((i_theta_i * n_phi_i + i_phi_i) * n_theta_o + i_theta_o)
/// * n_phi_o + i_phi_o.
struct RegularGrid {
  std::vector<double> theta_i;
  std::vector<double> phi_i;
  std::vector<double> theta_o;
  std::vector<double> phi_o;

  std::size_t size() const {
    return theta_i.size() * phi_i.size() * theta_o.size() * phi_o.size();
  }
  std::size_t index(std::size_t i_theta_i, std::size_t i_phi_i, std::size_t i_theta_o,
                    std::size_t i_phi_o) const {
    return ((i_theta_i * phi_i.size() + i_phi_i) * theta_o.size() + i_theta_o) * phi_o.size() +
           i_phi_o;
  }
};

/// The direction pairs of `grid` as samples in its documented order: angles set, values 0 and
/// not missing (synthetic tables and reconstructions fill in the values).
std::vector<BrdfSample> regular_grid_samples(const RegularGrid& grid);

/// A table of BRDF samples. Scattered by default; `grid` is set when `samples` is exactly the
/// regular grid in the order documented on RegularGrid (readers of gridded formats set it,
/// the interpolator needs it).
struct BrdfTable {
  /// 1 (monochrome: value[0] holds it and value[1], value[2] repeat it) or 3 (RGB).
  int channel_count = 3;
  std::vector<BrdfSample> samples;
  std::optional<RegularGrid> grid;
  /// True for tables that only depend on phi_o - phi_i: MERL (by its layout), tables with one
  /// phi_i (by construction; table/table_isotropy.h) and tables declared isotropic by the user.
  bool isotropic = false;
  /// Free-form provenance: "source_format", "source_file", "encoding", user metadata.
  std::map<std::string, std::string> metadata;

  std::size_t size() const { return samples.size(); }
  std::size_t observed_count() const;
  std::size_t missing_count() const { return samples.size() - observed_count(); }
};

}  // namespace brdfmap
