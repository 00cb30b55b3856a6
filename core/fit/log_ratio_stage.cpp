// The fitter's step for the robust log-ratio stage (log_ratio_stage.h).
#include "fit/log_ratio_stage.h"

#include <chrono>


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

}  // namespace

bool apply_log_ratio_stage(const std::vector<PreparedSample>& samples, const FitOptions& options,
                           const Rgb& measured_floor, FitParameters& params, FitDiagnostics& diag) {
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
  settings.measured_floor = measured_floor;
  const RealDataDecision decision = refine_for_real_data(samples, params, settings);
  report = decision.report;
  diag.timings_seconds["log_ratio"] =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  if (!report.taken) return false;
  params = decision.parameters;
  diag.isotropic = true;  // the stage's lobe is one isotropic GGX
  return true;
}

}  // namespace brdfmap
