// The scores of the real-data section (bench/real/README.md), on explicit lists of rows of a
// measured table, f the prediction and m the measurement (1/sr), both clamped at 0:
//   log = sqrt(mean over rows and channels of ln((f + 1e-3) / (m + 1e-3))^2)
//         (every direction counts alike: the diffuse body weighs as much as the peak; 1e-3 is
//         below the darkest diffuse of the paints, ~0.013)
//   rel = sqrt(sum (cos theta_i (f - m))^2 / sum (cos theta_i m)^2)   (the peak dominates)
// Channels are compared in the table's order. Rows without a prediction are counted as holes
// and left out of both sums.
#pragma once

#include <cstddef>
#include <limits>
#include <optional>
#include <vector>

#include "math/conventions.h"
#include "table/brdf_function.h"
#include "table/brdf_table.h"

namespace brdfmap::bench {

/// The offset of the log metric (1/sr).
constexpr double kLogOffset = 1e-3;

/// A finished score. NaN when no row had a prediction.
struct RealScore {
  double log = std::numeric_limits<double>::quiet_NaN();
  double rel = std::numeric_limits<double>::quiet_NaN();
  std::size_t rows = 0;   ///< rows scored
  std::size_t holes = 0;  ///< rows without a prediction
};

/// The sums behind log and rel; rows of several folds add into one score.
class ErrorSums {
 public:
  /// One row: prediction and measurement per channel (the first `channels` are scored).
  void add(const Rgb& predicted, const Rgb& measured, double theta_i, int channels);
  void add_hole() { ++holes_; }
  void merge(const ErrorSums& other);
  RealScore score() const;

 private:
  double squared_log_ = 0.0;
  double squared_error_ = 0.0;
  double squared_measured_ = 0.0;
  std::size_t values_ = 0;
  std::size_t rows_ = 0;
  std::size_t holes_ = 0;
};

/// Scores `predicted[r]` against table.samples[rows[r]] into `sums`.
void add_rows(const BrdfTable& table, const std::vector<std::size_t>& rows,
              const std::vector<std::optional<Rgb>>& predicted, ErrorSums& sums);

/// A model's values at table.samples[rows[r]] (std::nullopt where it has none).
std::vector<std::optional<Rgb>> predict_rows(const BrdfFunction& model, const BrdfTable& table,
                                             const std::vector<std::size_t>& rows);

/// The isotropy spread of a model on the rows' directions: each pair turned about the normal,
/// f(theta_i, phi_i + delta, theta_o, phi_o + delta) for delta = 0, 30, ..., 330 deg; per row and
/// channel (max - min) / (mean + 1e-3) over the 12 turns; the largest over rows and channels.
/// 0 for a rotation-invariant model.
double isotropy_spread(const BrdfFunction& model, const BrdfTable& table,
                       const std::vector<std::size_t>& rows);

/// The measured diffuse floor per channel as an albedo: pi times the 5th percentile of the
/// rows' values (clamped at 0). A fitted rho_d far below it means the diffuse was lost.
Rgb measured_floor(const BrdfTable& table, const std::vector<std::size_t>& rows);

/// Median of finite values (NaN when there is none).
double median_finite(std::vector<double> values);

}  // namespace brdfmap::bench
