// Scoring a reconstruction against the suite's truth on the dense direction set
// (METHOD.md section 5), split into the observed region and the missing region
// max(theta_i, theta_o) > 75 deg:
//   relative RMS of cosine-weighted values  sqrt(sum (f_hat - f)^2 cos^2 theta_i / sum f^2 cos^2 theta_i)
//   log RMS                                 sqrt(mean (log(1 + f_hat cos theta_i) - log(1 + f cos theta_i))^2)
// over every direction pair of the region and every channel.
#pragma once

#include <vector>

#include "model/brdf_function.h"
#include "synth/sample_table.h"

namespace brdfmap::bench {

/// The truth evaluated once on the scoring directions, with each pair's region.
struct TruthValues {
  std::vector<DirectionPair> directions;
  std::vector<Vec3> k1, k2;
  std::vector<Rgb> value;
  std::vector<bool> missing_region;
};

/// Evaluates `truth` on `directions`; a pair is in the missing region when
/// max(theta_i, theta_o) exceeds `missing_theta_deg`.
TruthValues evaluate_truth(const BrdfFunction& truth, const std::vector<DirectionPair>& directions,
                           double missing_theta_deg);

/// Errors of one reconstruction.
struct Score {
  double observed_relative_rms = 0.0;
  double missing_relative_rms = 0.0;
  double observed_log_rms = 0.0;
  double missing_log_rms = 0.0;
  long holes = 0;  ///< pairs where the reconstruction returned no value (scored as 0)
};

/// Scores `model` against the tabulated truth. `threads` > 1 splits the directions.
Score score_model(const BrdfFunction& model, const TruthValues& truth, int threads = 1);

}  // namespace brdfmap::bench
