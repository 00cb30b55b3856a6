// Scoring a reconstruction against the suite's truth (docs/method.md section 5) with
// core/fit/accuracy.h: relative RMS of cosine-weighted values and log RMS, split into the
// observed region and the missing region max(theta_i, theta_o) > 75 deg, on
// evaluation_directions(6, 15): theta 3, 9, ..., 87 deg and phi 7.5, 22.5, ..., 352.5 deg for
// incidence and view (129,600 pairs), all offset from the UTIA nodes the fits see.
#pragma once

#include <memory>
#include <vector>

#include "table/brdf_function.h"
#include "synth/sample_table.h"

namespace brdfmap::bench {

/// What a reconstruction is scored against.
struct TruthValues {
  std::shared_ptr<const BrdfFunction> truth;
  std::vector<DirectionPair> directions;
  double missing_theta = 0.0;  ///< radians
};

/// Theta step (deg) and phi step (deg) of the scoring directions.
constexpr double kScoringThetaStepDeg = 6.0;
constexpr double kScoringPhiStepDeg = 15.0;

/// The truth with the suite's scoring directions and cutoff (degrees).
TruthValues evaluate_truth(std::shared_ptr<const BrdfFunction> truth, double missing_theta_deg);

/// Errors of one reconstruction.
struct Score {
  double observed_relative_rms = 0.0;
  double missing_relative_rms = 0.0;
  double observed_log_rms = 0.0;
  double missing_log_rms = 0.0;
  long holes = 0;  ///< pairs where the reconstruction returned no value (left out of the sums)
};

/// Scores `model` against the truth.
Score score_model(const BrdfFunction& model, const TruthValues& truth);

}  // namespace brdfmap::bench
