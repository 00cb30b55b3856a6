#include "real/real_scoring.h"

#include <algorithm>
#include <cmath>

namespace brdfmap::bench {

void ErrorSums::add(const Rgb& predicted, const Rgb& measured, double theta_i, int channels) {
  const double cosine = std::cos(theta_i);
  for (int c = 0; c < channels; ++c) {
    // Why clamped: instruments write small negative values (noise around 0); a BRDF is >= 0.
    const double f = std::max(predicted[c], 0.0);
    const double m = std::max(measured[c], 0.0);
    const double log_ratio = std::log((f + kLogOffset) / (m + kLogOffset));
    squared_log_ += log_ratio * log_ratio;
    squared_error_ += (cosine * (f - m)) * (cosine * (f - m));
    squared_measured_ += (cosine * m) * (cosine * m);
    ++values_;
  }
  ++rows_;
}

void ErrorSums::merge(const ErrorSums& other) {
  squared_log_ += other.squared_log_;
  squared_error_ += other.squared_error_;
  squared_measured_ += other.squared_measured_;
  values_ += other.values_;
  rows_ += other.rows_;
  holes_ += other.holes_;
}

RealScore ErrorSums::score() const {
  RealScore out;
  out.rows = rows_;
  out.holes = holes_;
  if (values_ == 0) return out;
  out.log = std::sqrt(squared_log_ / static_cast<double>(values_));
  // Why guarded: an all-black held-out block has no relative error to speak of.
  out.rel = squared_measured_ > 0.0 ? std::sqrt(squared_error_ / squared_measured_)
                                    : std::numeric_limits<double>::quiet_NaN();
  return out;
}

void add_rows(const BrdfTable& table, const std::vector<std::size_t>& rows,
              const std::vector<std::optional<Rgb>>& predicted, ErrorSums& sums) {
  for (std::size_t r = 0; r < rows.size(); ++r) {
    const BrdfSample& s = table.samples[rows[r]];
    if (!predicted[r]) {
      sums.add_hole();
      continue;
    }
    sums.add(*predicted[r], s.value, s.theta_i, table.channel_count);
  }
}

std::vector<std::optional<Rgb>> predict_rows(const BrdfFunction& model, const BrdfTable& table,
                                             const std::vector<std::size_t>& rows) {
  std::vector<std::optional<Rgb>> out;
  out.reserve(rows.size());
  for (std::size_t r : rows) {
    const BrdfSample& s = table.samples[r];
    out.push_back(model.evaluate(direction_from_spherical(s.theta_i, s.phi_i),
                                 direction_from_spherical(s.theta_o, s.phi_o)));
  }
  return out;
}

double isotropy_spread(const BrdfFunction& model, const BrdfTable& table,
                       const std::vector<std::size_t>& rows) {
  constexpr int kTurns = 12;
  double worst = 0.0;
  for (std::size_t r : rows) {
    const BrdfSample& s = table.samples[r];
    Rgb low{}, high{}, sum{};
    low.fill(std::numeric_limits<double>::infinity());
    high.fill(-std::numeric_limits<double>::infinity());
    sum.fill(0.0);
    int turns = 0;
    for (int t = 0; t < kTurns; ++t) {
      const double delta = degrees_to_radians(30.0 * t);
      const std::optional<Rgb> v =
          model.evaluate(direction_from_spherical(s.theta_i, s.phi_i + delta),
                         direction_from_spherical(s.theta_o, s.phi_o + delta));
      if (!v) continue;
      ++turns;
      for (int c = 0; c < 3; ++c) {
        low[c] = std::min(low[c], (*v)[c]);
        high[c] = std::max(high[c], (*v)[c]);
        sum[c] += (*v)[c];
      }
    }
    if (turns == 0) continue;
    for (int c = 0; c < table.channel_count; ++c) {
      // Why the offset: the log metric's 1e-3 keeps a black direction from dividing by 0.
      const double mean = sum[c] / turns;
      worst = std::max(worst, (high[c] - low[c]) / (std::max(mean, 0.0) + kLogOffset));
    }
  }
  return worst;
}

Rgb measured_floor(const BrdfTable& table, const std::vector<std::size_t>& rows) {
  Rgb out{0.0, 0.0, 0.0};
  if (rows.empty()) return out;
  for (int c = 0; c < 3; ++c) {
    std::vector<double> values;
    values.reserve(rows.size());
    for (std::size_t r : rows) values.push_back(std::max(table.samples[r].value[c], 0.0));
    const std::size_t k = static_cast<std::size_t>(0.05 * static_cast<double>(values.size() - 1));
    std::nth_element(values.begin(), values.begin() + static_cast<std::ptrdiff_t>(k), values.end());
    out[c] = kPi * values[k];
  }
  return out;
}

double median_finite(std::vector<double> values) {
  values.erase(
      std::remove_if(values.begin(), values.end(), [](double v) { return !std::isfinite(v); }),
      values.end());
  if (values.empty()) return std::numeric_limits<double>::quiet_NaN();
  std::sort(values.begin(), values.end());
  const std::size_t n = values.size();
  return n % 2 == 1 ? values[n / 2] : 0.5 * (values[n / 2 - 1] + values[n / 2]);
}

}  // namespace brdfmap::bench
