#include "suite/scoring.h"

#include "fit/accuracy.h"

namespace brdfmap::bench {

TruthValues evaluate_truth(std::shared_ptr<const BrdfFunction> truth, double missing_theta_deg) {
  TruthValues out;
  out.truth = std::move(truth);
  out.directions = evaluation_directions(kScoringThetaStepDeg, kScoringPhiStepDeg);
  out.missing_theta = degrees_to_radians(missing_theta_deg);
  return out;
}

Score score_model(const BrdfFunction& model, const TruthValues& truth) {
  const AccuracyReport report =
      measure_accuracy(model, *truth.truth, truth.directions, truth.missing_theta);
  Score score;
  score.observed_relative_rms = report.observed.rel_rms_cos;
  score.missing_relative_rms = report.missing.rel_rms_cos;
  score.observed_log_rms = report.observed.log_rms;
  score.missing_log_rms = report.missing.log_rms;
  score.holes = static_cast<long>(report.observed.undefined + report.missing.undefined);
  return score;
}

}  // namespace brdfmap::bench
