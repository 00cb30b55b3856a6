// The fitter's step for the robust log-ratio stage (log_ratio_stage.h).
#include "fit/log_ratio_stage.h"

#include <cmath>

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

/// True when every lobe is circular (alpha_x = alpha_y of the elliptical form).
bool isotropic_lobes(const FitParameters& params) {
  for (const DensityParameters& lobe : params.lobes) {
    if (lobe.form != DensityForm::elliptical) return false;
    if (std::abs(lobe.alpha_x - lobe.alpha_y) > 1e-12 * std::max(lobe.alpha_x, lobe.alpha_y)) return false;
  }
  return true;
}

}  // namespace

bool apply_log_ratio_stage(const std::vector<PreparedSample>& samples, const FitOptions& options,
                           const Rgb& measured_floor, FitParameters& params, FitDiagnostics& diag) {
  LogRatioStageReport& report = diag.log_ratio;
  if (options.log_ratio_stage == LogRatioStage::off) {
    report.reason = "not run: off";
    return false;
  }
  if (options.isotropy == Isotropy::anisotropic || options.per_channel_lobe || !isotropic_lobes(params)) {
    report.reason = "not run: its lobe is one isotropic GGX and the fit's is anisotropic or per channel";
    return false;
  }
  RealDataStageSettings settings;
  settings.loss = loss_of(options.log_ratio_stage);
  settings.body = options.body;
  settings.measured_floor = measured_floor;
  const RealDataDecision decision = refine_for_real_data(samples, params, settings);
  report = decision.report;
  if (!report.taken) return false;
  params = decision.parameters;
  diag.isotropic = true;
  diag.isotropy_reason += "; the log-ratio stage's lobe, kept, is isotropic GGX";
  diag.amplitude_reason = "bounded per channel (F <= 1 at every angle), fitted by the log-ratio stage; before it: " +
                          diag.amplitude_reason;
  return true;
}

}  // namespace brdfmap
