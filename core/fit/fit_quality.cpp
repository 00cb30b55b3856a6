// Fit quality on the observed samples (fit_quality.h): the docs/method.md section 5 errors on the
// table's own directions, and the theta_i x theta_o cell holding most of the residual.
#include "fit/fit_quality.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <optional>
#include <vector>

#include "math/conventions.h"
#include "math/incidence_direction.h"
#include "math/outgoing_direction.h"
#include "table/brdf_function.h"
#include "table/brdf_table.h"

namespace brdfmap {

namespace {

/// Cells per theta axis: 0-15, 15-30, ..., 75-90 degrees.
constexpr int kCells = static_cast<int>(90.0 / kQualityCellDegrees + 0.5);

/// The cell of an elevation. Why the 1e-9: grid nodes such as 15 degrees come back from
/// radians as 14.999999999999998 and belong to the cell they start, not the one below.
int cell_of(double theta) {
  const int cell = static_cast<int>(std::floor(radians_to_degrees(theta) / kQualityCellDegrees + 1e-9));
  return std::clamp(cell, 0, kCells - 1);
}

/// One value's terms of the sums below. Computed once per value and added to its channel's,
/// the overall and its cell's sums (three logarithms per value, not nine).
struct Terms {
  double squared_error = 0.0, squared_value = 0.0, squared_log = 0.0, squared_ratio = 0.0;

  /// f^ and f, the fitted and the measured value, and the cosine of theta_i.
  Terms(double f_hat, double f, double cosine) {
    const double f_cos = f * cosine;
    const double f_hat_cos = f_hat * cosine;
    squared_error = (f_hat_cos - f_cos) * (f_hat_cos - f_cos);
    squared_value = f_cos * f_cos;
    const double dl = std::log1p(std::max(f_hat_cos, 0.0)) - std::log1p(std::max(f_cos, 0.0));
    squared_log = dl * dl;
    const double r = std::log((std::max(f_hat, 0.0) + kLogRatioOffset) / (std::max(f, 0.0) + kLogRatioOffset));
    squared_ratio = r * r;
  }
};

/// Sums of one channel (or of all channels together).
struct Sums {
  double squared_error = 0.0;  ///< sum (f^ - f)^2 cos^2 theta_i
  double squared_value = 0.0;  ///< sum f^2 cos^2 theta_i
  double squared_log = 0.0;    ///< sum (log(1 + f^ cos) - log(1 + f cos))^2
  double squared_ratio = 0.0;  ///< sum ln((f^ + 1e-3) / (f + 1e-3))^2
  std::size_t values = 0;

  void add(const Terms& t) {
    squared_error += t.squared_error;
    squared_value += t.squared_value;
    squared_log += t.squared_log;
    squared_ratio += t.squared_ratio;
    ++values;
  }
  double log_ratio_rms() const { return values > 0 ? std::sqrt(squared_ratio / values) : 0.0; }
  double rel_rms_cos() const {
    return squared_value > 0.0 ? std::sqrt(squared_error / squared_value) : 0.0;
  }
  double log_rms() const { return values > 0 ? std::sqrt(squared_log / values) : 0.0; }
};

/// A finite number, or 0: the quality goes to JSON, which has no NaN or infinity.
double finite_or_zero(double value) { return std::isfinite(value) ? value : 0.0; }

/// The sums of every compared sample, added in sample order.
class QualitySums {
 public:
  QualitySums() : cells_(static_cast<std::size_t>(kCells * kCells)), cell_samples_(cells_.size(), 0) {}

  /// One sample: the model's value f^, the measured f, cos theta_i and the angles.
  void add(const Rgb& predicted, const Rgb& value, double cosine, double theta_i, double theta_o) {
    const std::size_t cell = static_cast<std::size_t>(cell_of(theta_i) * kCells + cell_of(theta_o));
    for (int c = 0; c < 3; ++c) {
      const Terms terms(predicted[c], value[c], cosine);
      channels_[c].add(terms);
      overall_.add(terms);
      cells_[cell].add(terms);
    }
    ++cell_samples_[cell];
    ++samples_;
  }
  FitQuality quality() const;

 private:
  std::array<Sums, 3> channels_{};
  Sums overall_;
  std::vector<Sums> cells_;
  std::vector<std::size_t> cell_samples_;
  std::size_t samples_ = 0;
};

FitQuality QualitySums::quality() const {
  const std::array<Sums, 3>& channels = channels_;
  const Sums& overall = overall_;
  const std::vector<Sums>& cells = cells_;
  const std::vector<std::size_t>& cell_samples = cell_samples_;
  const std::size_t samples = samples_;
  FitQuality quality;
  quality.samples = samples;
  quality.assessed = samples > 0;
  if (samples == 0) return quality;
  for (int c = 0; c < 3; ++c) {
    quality.channels[c].rel_rms_cos = finite_or_zero(channels[c].rel_rms_cos());
    quality.channels[c].log_rms = finite_or_zero(channels[c].log_rms());
    quality.channels[c].log_ratio_rms = finite_or_zero(channels[c].log_ratio_rms());
  }
  quality.log_ratio_rms = finite_or_zero(overall.log_ratio_rms());
  if (overall.squared_ratio > 0.0 && std::isfinite(overall.squared_ratio)) {
    std::size_t worst = 0;
    for (std::size_t i = 1; i < cells.size(); ++i) {
      if (cells[i].squared_ratio > cells[worst].squared_ratio) worst = i;
    }
    LogRatioRegion& region = quality.worst_log_region;
    region.theta_i_min_deg = (static_cast<int>(worst) / kCells) * kQualityCellDegrees;
    region.theta_i_max_deg = region.theta_i_min_deg + kQualityCellDegrees;
    region.theta_o_min_deg = (static_cast<int>(worst) % kCells) * kQualityCellDegrees;
    region.theta_o_max_deg = region.theta_o_min_deg + kQualityCellDegrees;
    region.share = finite_or_zero(cells[worst].squared_ratio / overall.squared_ratio);
    region.log_ratio_rms = finite_or_zero(cells[worst].log_ratio_rms());
    region.samples = cell_samples[worst];
  }
  quality.rel_rms_cos = finite_or_zero(overall.rel_rms_cos());
  quality.log_rms = finite_or_zero(overall.log_rms());

  // The worst region: the largest share of the squared residual (the first cell on ties, in
  // theta_i-major order). None when the residual is zero everywhere.
  if (overall.squared_error > 0.0 && std::isfinite(overall.squared_error)) {
    std::size_t worst = 0;
    for (std::size_t i = 1; i < cells.size(); ++i) {
      if (cells[i].squared_error > cells[worst].squared_error) worst = i;
    }
    const int i_theta_i = static_cast<int>(worst) / kCells;
    const int i_theta_o = static_cast<int>(worst) % kCells;
    ResidualRegion& region = quality.worst_region;
    region.theta_i_min_deg = i_theta_i * kQualityCellDegrees;
    region.theta_i_max_deg = (i_theta_i + 1) * kQualityCellDegrees;
    region.theta_o_min_deg = i_theta_o * kQualityCellDegrees;
    region.theta_o_max_deg = (i_theta_o + 1) * kQualityCellDegrees;
    region.share = finite_or_zero(cells[worst].squared_error / overall.squared_error);
    region.rel_rms_cos = finite_or_zero(cells[worst].rel_rms_cos());
    region.samples = cell_samples[worst];
  }
  return quality;
}

}  // namespace

FitQuality assess_fit_quality(const BrdfTable& table, const BrdfFunction& model) {
  QualitySums sums;
  IncidenceDirection incidence;
  OutgoingDirection outgoing;
  for (const BrdfSample& s : table.samples) {
    if (s.missing) continue;
    if (!std::isfinite(s.value[0]) || !std::isfinite(s.value[1]) || !std::isfinite(s.value[2])) continue;
    const Vec3 k1 = incidence.at(s.theta_i, s.phi_i);
    const double cosine = incidence.cos_theta();
    const Vec3 k2 = outgoing.at(s.theta_o, s.phi_o);
    // On or below the horizon the BRDF is not defined; the fitter skips these samples too.
    if (k1.z <= 1e-6 || k2.z <= 1e-6) continue;
    const std::optional<Rgb> predicted = model.evaluate(k1, k2);
    if (!predicted) continue;
    sums.add(*predicted, s.value, cosine, s.theta_i, s.theta_o);
  }
  return sums.quality();
}

FitQuality assess_fit_quality(const std::vector<PreparedSample>& samples, const std::vector<Rgb>& model_values) {
  QualitySums sums;
  // cos theta_i once per run of the same theta_i (std::cos of the same angle: the same number).
  double theta = 0.0, cosine = 1.0;
  bool known = false;
  for (std::size_t i = 0; i < samples.size(); ++i) {
    const PreparedSample& s = samples[i];
    if (!known || std::memcmp(&theta, &s.theta_i, sizeof theta) != 0) {
      theta = s.theta_i;
      cosine = std::cos(theta);
      known = true;
    }
    sums.add(model_values[i], s.value, cosine, s.theta_i, s.theta_o);
  }
  return sums.quality();
}

}  // namespace brdfmap
