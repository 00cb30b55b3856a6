// How well a fitted BRDF reproduces the samples it was fitted to (issue 10): the numbers a user
// compares presets and options by, instead of the MAP objective (which depends on the grid and
// the prior and so is not comparable across settings).
#pragma once

#include <array>
#include <cstddef>
#include <string>
#include <vector>

#include "fit/prepared_sample.h"
#include "math/conventions.h"

namespace brdfmap {

struct BrdfTable;
class BrdfFunction;

/// Errors on the observed samples of one channel (docs/method.md section 5 metrics, on the table's
/// own directions): relative RMS of cosine-weighted values and RMS of log(1 + f cos theta_i).
struct ChannelQuality {
  double rel_rms_cos = 0.0;
  double log_rms = 0.0;
  /// RMS of ln((f^ + 1e-3) / (f + 1e-3)) (kLogRatioOffset, values clamped at 0): every
  /// direction counts alike, so a lost diffuse body shows here, not in log_rms, whose values
  /// f cos theta_i of a dark body are all near 0 (log(1 + x) ~ x).
  double log_ratio_rms = 0.0;
};

/// The offset of the log ratio (1/sr): below a paint's darkest body (~0.013 1/sr), so dark
/// directions count, and above a detector's zero, so dropouts stay finite.
inline constexpr double kLogRatioOffset = 1e-3;

/// The cell of theta_i x theta_o (degrees) holding the largest share of the squared log ratio.
struct LogRatioRegion {
  double theta_i_min_deg = 0.0, theta_i_max_deg = 0.0;
  double theta_o_min_deg = 0.0, theta_o_max_deg = 0.0;
  double share = 0.0;          ///< fraction of the total squared log ratio inside the region
  double log_ratio_rms = 0.0;  ///< inside the region, all channels
  std::size_t samples = 0;
};

/// The region (a cell of theta_i x theta_o, in degrees) holding the largest share of the
/// squared cosine-weighted residual.
struct ResidualRegion {
  double theta_i_min_deg = 0.0, theta_i_max_deg = 0.0;
  double theta_o_min_deg = 0.0, theta_o_max_deg = 0.0;
  double share = 0.0;        ///< fraction of the total squared residual inside the region
  double rel_rms_cos = 0.0;  ///< relative RMS inside the region
  std::size_t samples = 0;
};

/// Fit quality on the observed samples.
struct FitQuality {
  bool assessed = false;     ///< false when the fit failed before a model existed
  std::size_t samples = 0;   ///< observed samples compared (above the horizon, finite)
  std::array<ChannelQuality, 3> channels{};
  double rel_rms_cos = 0.0;  ///< over all channels
  double log_rms = 0.0;      ///< over all channels
  double log_ratio_rms = 0.0;  ///< over all channels (ChannelQuality::log_ratio_rms)
  ResidualRegion worst_region;
  LogRatioRegion worst_log_region;  ///< all zero when the log ratio is 0 everywhere
  /// Relative change of the model's predictions in the last outer iteration (the quantity the
  /// outer loop's tolerance is compared with), or in the GGX refinement's last iteration on all
  /// samples when its lobe was kept; with status iteration_cap it says how far from settled the
  /// fit was.
  double last_relative_change = 0.0;
  /// True when last_relative_change is above the tolerance: the fit was still moving when it
  /// stopped (status iteration_cap). The result is usable; more outer iterations could change it.
  bool still_moving = false;
};

/// Width (degrees) of the theta_i x theta_o cells searched for the worst region.
inline constexpr double kQualityCellDegrees = 15.0;

/// Compares `model` with the observed samples of `table`: every sample that is not missing,
/// has three finite values and has both directions above the horizon (cos theta > 1e-6, the
/// fitter's rule), and where the model has a value. Per channel and over all channels:
///
///   rel_rms_cos = sqrt( sum (f^ - f)^2 cos^2 theta_i / sum f^2 cos^2 theta_i )
///                 (0 when the denominator is 0)
///   log_rms     = sqrt( mean (log(1 + f^ cos theta_i) - log(1 + f cos theta_i))^2 )
///                 (values clamped at 0 inside the logarithm: measured noise can be negative)
///   log_ratio_rms = sqrt( mean ln((f^ + 1e-3) / (f + 1e-3))^2 )   (both clamped at 0)
///
/// (the docs/method.md section 5 metrics of fit/accuracy.h, on the table's own directions). The
/// samples are binned by theta_i and theta_o into kQualityCellDegrees cells; worst_region is
/// the cell with the largest share of the total squared cosine-weighted residual (all zero, with
/// samples 0, when the residual is 0 everywhere). `assessed` is true when at least one sample
/// was compared. last_relative_change and still_moving are left at their defaults: the fitter
/// fills them.
FitQuality assess_fit_quality(const BrdfTable& table, const BrdfFunction& model);

/// The same from a model's values at the fitter's samples of the table (prepare_samples: the
/// samples compared above, in table order), one per sample: the same numbers as the table's
/// assessment of that model.
FitQuality assess_fit_quality(const std::vector<PreparedSample>& samples, const std::vector<Rgb>& model_values);

}  // namespace brdfmap
