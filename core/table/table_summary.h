// Descriptive figures of a BrdfTable: what `brdfmap info` prints and the service can report.
#pragma once

#include <array>
#include <cstddef>

#include "table/brdf_table.h"

namespace brdfmap {

/// Smallest and largest value of an angle over the observed samples (radians); both NaN when
/// no sample is observed.
struct AngleRange {
  double min = 0.0;
  double max = 0.0;
};

/// Summary of a table. Ranges, extremes and negatives are over the observed samples and the
/// table's channel_count channels only (missing samples hold NaN by convention).
struct TableSummary {
  std::size_t sample_count = 0;
  std::size_t observed_count = 0;
  std::size_t missing_count = 0;
  double missing_fraction = 0.0;  ///< missing_count / sample_count (0 for an empty table)
  int channel_count = 3;
  bool gridded = false;
  /// theta_i, phi_i, theta_o, phi_o axis sizes when gridded, zeros otherwise.
  std::array<std::size_t, 4> grid_shape{0, 0, 0, 0};
  bool isotropic = false;     ///< table.isotropic, or single_phi_i
  bool single_phi_i = false;  ///< every observed sample has the same phi_i (table_isotropy.h)
  AngleRange theta_i, phi_i, theta_o, phi_o;
  Rgb value_min{0.0, 0.0, 0.0};  ///< per channel; NaN when nothing is observed
  Rgb value_max{0.0, 0.0, 0.0};
  std::size_t negative_count = 0;  ///< observed channel values < 0 (detector negatives)
  std::size_t nan_count = 0;       ///< channel values that are NaN (missing samples included)
};

/// Computes the summary in one pass over the samples.
TableSummary summarize_table(const BrdfTable& table);

}  // namespace brdfmap
