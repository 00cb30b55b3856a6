// The fit verdict (quality_verdict.h).
#include "fit/quality_verdict.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <memory>
#include <sstream>
#include <optional>
#include <utility>
#include <vector>

#include "fit/diffuse_separation.h"
#include "fit/log_ratio_fit.h"
#include "model/fitted_brdf.h"
#include "model/measured_response.h"
#include "table/brdf_table.h"

namespace brdfmap {

namespace {
constexpr const char* kChannelNames[3] = {"r", "g", "b"};
// F above 1 by less than this is rounding of a bounded fit.
constexpr double kAmplitudeRounding = 1e-9;

double median_of(std::vector<double>& values) {
  const auto middle = values.begin() + static_cast<std::ptrdiff_t>(values.size() / 2);
  std::nth_element(values.begin(), middle, values.end());
  return *middle;
}

/// HighlightCheck::channel_peak_width_deg of the measured samples.
Rgb peak_widths(const BrdfTable& table, const FitParameters& parameters) {
  const double cap = degrees_to_radians(kPeakWidthCapDeg);
  Rgb moment{0.0, 0.0, 0.0}, mass{0.0, 0.0, 0.0};
  for (const BrdfSample& s : table.samples) {
    if (s.missing) continue;
    const Vec3 k1 = direction_from_spherical(s.theta_i, s.phi_i), k2 = direction_from_spherical(s.theta_o, s.phi_o);
    if (k1.z <= 0.0 || k2.z <= 0.0) continue;
    const double theta_h = std::acos(std::clamp(half_vector(k1, k2).z, -1.0, 1.0));
    if (!(theta_h < cap)) continue;
    for (int c = 0; c < 3; ++c) {
      const double excess = s.value[c] - parameters.rho_d[c] / kPi;
      if (!(excess > 0.0) || !std::isfinite(excess)) continue;
      moment[c] += excess * theta_h * theta_h;
      mass[c] += excess;
    }
  }
  Rgb width{0.0, 0.0, 0.0};
  for (int c = 0; c < 3; ++c) width[c] = mass[c] > 0.0 ? radians_to_degrees(std::sqrt(moment[c] / mass[c])) : 0.0;
  return width;
}

HighlightCheck check_highlight(const BrdfTable& table, const FitParameters& parameters) {
  HighlightCheck h;
  std::vector<std::pair<double, std::size_t>> bright;
  for (std::size_t j = 0; j < table.samples.size(); ++j) {
    const BrdfSample& s = table.samples[j];
    if (s.missing) continue;
    const double mean = (s.value[0] + s.value[1] + s.value[2]) / 3.0;
    if (std::isfinite(mean)) bright.emplace_back(mean, j);
  }
  if (bright.empty()) return h;
  const std::size_t count = std::min(
      bright.size(), std::max(kMinHighlightSamples, static_cast<std::size_t>(kHighlightFraction * bright.size())));
  std::partial_sort(bright.begin(), bright.begin() + static_cast<std::ptrdiff_t>(count), bright.end(),
                    [](const auto& a, const auto& b) { return a.first > b.first; });
  // As the instrument reads the fit: the highlight is compared with measured values.
  const std::shared_ptr<const BrdfFunction> read = as_measured(parameters);
  const BrdfFunction& model = *read;
  std::vector<double> per_sample;  // the channels' mean log ratio of each evaluated sample
  std::array<std::vector<double>, 3> per_channel;  // each channel's log ratio of each evaluated sample
  double squares = 0.0;
  h.theta_i_min_deg = 90.0;
  for (std::size_t k = 0; k < count; ++k) {
    const BrdfSample& s = table.samples[bright[k].second];
    const Vec3 k1 = direction_from_spherical(s.theta_i, s.phi_i), k2 = direction_from_spherical(s.theta_o, s.phi_o);
    const std::optional<Rgb> f = model.evaluate(k1, k2);
    if (!f) continue;
    double mean = 0.0;
    for (int c = 0; c < 3; ++c) {
      const double r = log_ratio((*f)[c], s.value[c], kLogRatioOffset);
      mean += r / 3.0;
      squares += r * r;
      per_channel[c].push_back(r);
    }
    per_sample.push_back(mean);
    h.threshold = bright[k].first;
    h.theta_i_min_deg = std::min(h.theta_i_min_deg, radians_to_degrees(s.theta_i));
    h.theta_i_max_deg = std::max(h.theta_i_max_deg, radians_to_degrees(s.theta_i));
  }
  if (per_sample.empty()) return HighlightCheck{};
  h.samples = per_sample.size();
  h.median_log_ratio = median_of(per_sample);
  for (int c = 0; c < 3; ++c) h.channel_median_log_ratio[c] = median_of(per_channel[c]);
  h.rms_log_ratio = std::sqrt(squares / (3.0 * static_cast<double>(per_sample.size())));
  return h;
}
/// The dark samples of `table` under `parameters`, their share of the squared log ratio taken
/// from `quality` (assess_fit_quality of the same model, as the instrument reads it, over the
/// same samples: not missing, finite, above the horizon). Only the samples that read dark are
/// evaluated: the table-wide sum is the quality's.
DarkSamples find_dark_samples(const BrdfTable& table, const FitParameters& parameters, const FitQuality& quality) {
  if (!quality.assessed) return DarkSamples{};
  const std::shared_ptr<const BrdfFunction> read = as_measured(parameters);
  DarkSamples d;
  double dark = 0.0;
  d.theta_i_min_deg = d.theta_o_min_deg = 90.0;
  d.predicted_min = std::numeric_limits<double>::infinity();
  for (const BrdfSample& s : table.samples) {
    if (s.missing) continue;
    const double measured = std::max({s.value[0], s.value[1], s.value[2]});
    // Also false for a NaN value, which the quality leaves out.
    if (!(measured <= kDarkValue) || !std::isfinite(s.value[0] + s.value[1] + s.value[2])) continue;
    const Vec3 k1 = direction_from_spherical(s.theta_i, s.phi_i), k2 = direction_from_spherical(s.theta_o, s.phi_o);
    if (k1.z <= 1e-6 || k2.z <= 1e-6) continue;
    const std::optional<Rgb> f = read->evaluate(k1, k2);
    if (!f) continue;
    const double predicted = std::max({(*f)[0], (*f)[1], (*f)[2]});
    if (!(predicted > kDarkPrediction)) continue;
    for (int c = 0; c < 3; ++c) {
      const double r = log_ratio((*f)[c], s.value[c], kLogRatioOffset);
      dark += r * r;
    }
    d.max_measured = d.samples == 0 ? measured : std::max(d.max_measured, measured);
    ++d.samples;
    d.predicted_min = std::min(d.predicted_min, predicted);
    d.predicted_max = std::max(d.predicted_max, predicted);
    d.theta_i_min_deg = std::min(d.theta_i_min_deg, radians_to_degrees(s.theta_i));
    d.theta_i_max_deg = std::max(d.theta_i_max_deg, radians_to_degrees(s.theta_i));
    d.theta_o_min_deg = std::min(d.theta_o_min_deg, radians_to_degrees(s.theta_o));
    d.theta_o_max_deg = std::max(d.theta_o_max_deg, radians_to_degrees(s.theta_o));
  }
  if (d.samples == 0) return DarkSamples{};
  d.max_measured = std::max(d.max_measured, 0.0);
  const double values = 3.0 * static_cast<double>(quality.samples);
  const double all = std::max(quality.log_ratio_rms * quality.log_ratio_rms * values, dark);
  d.share = all > 0.0 ? dark / all : 0.0;
  const double rest = values - 3.0 * static_cast<double>(d.samples);
  d.log_ratio_rms_without = rest > 0.0 ? std::sqrt(std::max(all - dark, 0.0) / rest) : 0.0;
  return d;
}
}  // namespace

double HighlightCheck::tint() const {
  const Rgb& r = channel_median_log_ratio;
  return std::max({r[0], r[1], r[2]}) - std::min({r[0], r[1], r[2]});
}

double HighlightCheck::peak_width_spread() const {
  const Rgb& w = channel_peak_width_deg;
  const double narrowest = std::min({w[0], w[1], w[2]});
  return narrowest > 0.0 ? std::max({w[0], w[1], w[2]}) / narrowest - 1.0 : 0.0;
}

QualityVerdict judge_fit(const BrdfTable& table, const FitParameters& parameters, const FitQuality& quality) {
  return judge_fit(table, parameters, quality, estimate_diffuse_albedo(table));
}

QualityVerdict judge_fit(const BrdfTable& table, const FitParameters& parameters, const FitQuality& quality,
                         const Rgb& measured_floor) {
  QualityVerdict v;
  v.measured_floor = measured_floor;
  std::ostringstream lost;
  lost.precision(3);
  for (int c = 0; c < 3; ++c) {
    // F = a + b (1 - c)^n runs between a (normal) and a + b (grazing).
    v.max_amplitude = std::max({v.max_amplitude, parameters.fresnel_r0[c], parameters.fresnel_r0[c] + parameters.fresnel_rise[c]});
    if (parameters.rho_d[c] < kDiffuseFloorFraction * v.measured_floor[c]) {
      if (v.diffuse_lost) lost << ", ";
      lost << kChannelNames[c] << " " << parameters.rho_d[c] << " (measured floor " << v.measured_floor[c] << ")";
      v.diffuse_lost = true;
    }
  }
  v.amplitude_above_one = v.max_amplitude > 1.0 + kAmplitudeRounding;
  v.misses_rows = quality.assessed && quality.log_ratio_rms > kLogRatioNoiseFloor;
  v.highlight = check_highlight(table, parameters);
  v.highlight_missed = v.highlight.samples > 0 && std::abs(v.highlight.median_log_ratio) > kHighlightTolerance;
  v.highlight_tinted = v.highlight.samples > 0 && v.highlight.tint() > kHighlightTintTolerance;
  // Measured only where it explains something (a pass over every sample's directions).
  if (v.highlight_tinted) v.highlight.channel_peak_width_deg = peak_widths(table, parameters);
  v.dark = find_dark_samples(table, parameters, quality);
  std::ostringstream line;
  line.precision(3);
  auto separator = [&] {
    if (line.tellp() > 0) line << "; ";
  };
  if (v.misses_rows) {
    const LogRatioRegion& r = quality.worst_log_region;
    line << "the fit misses its own rows: log-ratio RMS " << quality.log_ratio_rms << " (noise floor "
         << kLogRatioNoiseFloor << "), worst at theta_i " << r.theta_i_min_deg << "-" << r.theta_i_max_deg
         << ", theta_o " << r.theta_o_min_deg << "-" << r.theta_o_max_deg << " deg (" << 100.0 * r.share
         << " % of it)";
  }
  if (v.dark.samples > 0 && (v.misses_rows || v.dark.share >= kDarkShare)) {
    separator();
    const DarkSamples& d = v.dark;
    const auto range = [&](double lo, double hi) {
      line << std::lround(lo);
      if (std::lround(hi) != std::lround(lo)) line << "-" << std::lround(hi);
    };
    line << d.samples << (d.samples == 1 ? " sample reads" : " samples read") << " dark in every channel (at most "
         << d.max_measured << " 1/sr) where the fit predicts " << d.predicted_min;
    if (d.predicted_max > 1.005 * d.predicted_min) line << "-" << d.predicted_max;
    line << " 1/sr, at theta_i ";
    range(d.theta_i_min_deg, d.theta_i_max_deg);
    line << ", theta_o ";
    range(d.theta_o_min_deg, d.theta_o_max_deg);
    line << " deg: " << std::lround(100.0 * d.share) << " % of the log-ratio error, " << d.log_ratio_rms_without
         << " without " << (d.samples == 1 ? "it" : "them")
         << " (a detector or its arm in the beam's path, or a dropout: no reflectance reads 0 there)";
  }
  if (v.highlight_missed) {
    separator();
    const HighlightCheck& h = v.highlight;
    const double percent = 100.0 * std::abs(std::exp(h.median_log_ratio) - 1.0);
    line << "the highlight is " << percent << " % too " << (h.median_log_ratio < 0.0 ? "dim" : "bright")
         << " (median log ratio " << h.median_log_ratio << " over the " << h.samples
         << " brightest samples, above " << h.threshold << " 1/sr, at theta_i " << h.theta_i_min_deg << "-"
         << h.theta_i_max_deg << " deg)";
  }
  if (v.highlight_tinted) {
    separator();
    const HighlightCheck& h = v.highlight;
    line << "the highlight's colour is off: r/g/b at ";
    for (int c = 0; c < 3; ++c) {
      line << (c > 0 ? "/" : "") << std::lround(100.0 * std::exp(h.channel_median_log_ratio[c]));
    }
    line << " % of the measured (medians over the " << h.samples << " brightest samples)";
    if (h.peak_width_spread() > kPeakWidthSpread) {
      // The measurement's channels disagree in shape: no one lobe draws them all.
      line << ", and the measured peak's width about the mirror differs by channel (r/g/b ";
      for (int c = 0; c < 3; ++c) {
        line << (c > 0 ? "/" : "") << std::round(10.0 * h.channel_peak_width_deg[c]) / 10.0;
      }
      line << " deg): an instrument that reads each wavelength through a spot of its own, which one lobe "
              "for every channel draws between";
    }
  }
  if (v.diffuse_lost) {
    separator();
    line << "the diffuse is lost: rho_d " << lost.str() << " is below " << 100.0 * kDiffuseFloorFraction
         << " % of the measured floor";
  }
  if (v.amplitude_above_one) {
    separator();
    line << "F reaches " << v.max_amplitude << ", above a mirror's 1";
  }
  v.line = line.str();
  return v;
}

}  // namespace brdfmap
