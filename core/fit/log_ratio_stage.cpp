// The fitter's step for the robust log-ratio stage (log_ratio_stage.h).
#include "fit/log_ratio_stage.h"

#include <algorithm>
#include <chrono>
#include <cstddef>

#include "math/conventions.h"


namespace brdfmap {

namespace {

RobustLoss loss_of(LogRatioStage stage) {
  switch (stage) {
    case LogRatioStage::huber: return RobustLoss::huber;
    case LogRatioStage::cauchy: return RobustLoss::cauchy;
    case LogRatioStage::squared: return RobustLoss::squared;
    case LogRatioStage::soft_l1:
    case LogRatioStage::off: break;
  }
  return RobustLoss::soft_l1;
}

/// The measured diffuse floor per channel: the larger of the separation's rho_d and pi times the
/// 5th percentile of the values (a body rho_d / pi lies under every value but a few grazing ones).
Rgb measured_floor_of(const std::vector<PreparedSample>& samples, const Rgb& separated_rho_d) {
  Rgb out = separated_rho_d;
  if (samples.empty()) return out;
  std::vector<double> values(samples.size());
  const std::size_t k = static_cast<std::size_t>(0.05 * static_cast<double>(samples.size() - 1));
  for (int c = 0; c < 3; ++c) {
    for (std::size_t j = 0; j < samples.size(); ++j) values[j] = std::max(samples[j].value[c], 0.0);
    std::nth_element(values.begin(), values.begin() + static_cast<std::ptrdiff_t>(k), values.end());
    out[c] = std::max(out[c], kPi * values[k]);
  }
  return out;
}

}  // namespace

double lens_calibration(const FitOptions& options, const std::map<std::string, std::string>& metadata) {
  if (options.measured_response == MeasuredResponseMode::off || options.lens != LensMode::automatic) return 0.0;
  const auto name = metadata.find("astm.SYSTEM_NAME");
  return name != metadata.end() ? instrument_lens_distortion(name->second) : 0.0;
}

bool apply_log_ratio_stage(const std::vector<PreparedSample>& samples, const FitOptions& options,
                           const Rgb& separated_rho_d, bool one_azimuth,
                           const std::map<std::string, std::string>& metadata, FitParameters& params,
                           FitDiagnostics& diag, SampleValues* values) {
  LogRatioStageReport& report = diag.log_ratio;
  if (options.log_ratio_stage == LogRatioStage::off) {
    report.reason = "not run: off";
    return false;
  }
  if (options.isotropy == Isotropy::anisotropic || options.per_channel_lobe) {
    report.reason = "not run: its lobe is one isotropic GGX, and an anisotropic or per-channel lobe was asked for";
    return false;
  }
  // A density form or profile the user chose is kept as chosen: the stage replaces the lobe of
  // the default path (elliptical form, profile auto) only.
  if (options.density_form != DensityForm::elliptical || options.profile != ProfileMode::automatic ||
      options.amplitude == AmplitudeMode::schlick) {
    report.reason = std::string("not run: density ") + to_string(options.density_form) + ", profile " +
                    to_string(options.profile) + ", amplitude " + to_string(options.amplitude) +
                    " was asked for (the stage runs with elliptical, auto and a free or bounded amplitude)";
    return false;
  }
  const auto start = std::chrono::steady_clock::now();
  RealDataStageSettings settings;
  settings.loss = loss_of(options.log_ratio_stage);
  settings.body = options.body;
  settings.measured_floor = measured_floor_of(samples, separated_rho_d);
  settings.shared_rise = options.rise == RiseChannels::shared || options.rise == RiseChannels::automatic;
  settings.neutral_amplitude = options.rise == RiseChannels::neutral;
  settings.choose_neutral = options.rise == RiseChannels::automatic;
  settings.one_azimuth = one_azimuth && options.isotropy == Isotropy::automatic;
  // The chart of the spot of the instrument the file names: one, or none when it names none.
  std::vector<SpotChart> named_chart;
  if (const auto name = metadata.find("astm.SYSTEM_NAME"); name != metadata.end())
    if (const std::optional<SpotChart> chart = instrument_spot_chart(name->second)) named_chart.push_back(*chart);
  switch (options.measured_response) {
    case MeasuredResponseMode::off:
      settings.disk_sigmas.clear();
      settings.distortions.clear();
      settings.fit_tilt = false;
      break;
    case MeasuredResponseMode::on: break;  // both charts
    case MeasuredResponseMode::automatic:
      // The spot only where the file names an instrument whose spot is known: a spot on the
      // wrong chart fits the rows between measured ones and mispredicts an unseen incidence.
      settings.spot_charts = named_chart;
      break;
  }
  // A lens whose distortion is known is read through it unless the rows ask for another.
  settings.calibrated_distortion = lens_calibration(options, metadata);
  // A lens-imaging instrument images its normal-incidence rings, where a tilt shows most, on a
  // few hundred of its rows: its tilt is kept whenever it predicts the held-out rows better.
  if (named_chart == std::vector<SpotChart>{SpotChart::disk}) settings.tilt_margin = kLensTiltMargin;
  if (options.lens == LensMode::recorded) settings.distortions.clear();
  settings.any_lens = options.lens == LensMode::fitted;
  const RealDataDecision decision = refine_for_real_data(samples, params, settings, values);
  report = decision.report;
  diag.timings_seconds["log_ratio"] =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  if (!report.taken) return false;
  params = decision.parameters;
  diag.isotropic = true;  // the stage's lobe is one isotropic GGX
  return true;
}

}  // namespace brdfmap
