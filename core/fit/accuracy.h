// Accuracy of a BRDF against a known truth (docs/method.md section 5), split into the region the
// table observed and the region it did not (e.g. max(theta_i, theta_o) > 75 deg for UTIA):
//
//   rel_rms_cos = sqrt( sum (f^ - f)^2 cos^2 theta_i / sum f^2 cos^2 theta_i )
//   log_rms     = sqrt( mean (log(1 + f^ cos theta_i) - log(1 + f cos theta_i))^2 )
//
// over all channels and the given direction pairs. A candidate returning std::nullopt (a
// table outside its domain) is counted in `undefined` and left out of both sums.
#pragma once

#include <cstddef>
#include <vector>

#include "table/brdf_function.h"
#include "synth/sample_table.h"

namespace brdfmap {

/// Errors over one region.
struct RegionAccuracy {
  double rel_rms_cos = 0.0;
  double log_rms = 0.0;
  std::size_t count = 0;      ///< direction pairs compared
  std::size_t undefined = 0;  ///< pairs where the candidate had no value
};

/// Both regions.
struct AccuracyReport {
  RegionAccuracy observed;  ///< max(theta_i, theta_o) <= cutoff
  RegionAccuracy missing;   ///< max(theta_i, theta_o) > cutoff
};

/// Direction pairs the fits never see: theta in {step/2, 3 step/2, ...} below 90 degrees and
/// phi in {phi_step/2, ...} (degrees in), for incidence and view. Offset from the UTIA nodes.
std::vector<DirectionPair> evaluation_directions(double theta_step_deg = 6.0,
                                                 double phi_step_deg = 15.0);

/// Compares `candidate` with `truth` on `pairs`, splitting at `theta_cutoff` (radians).
AccuracyReport measure_accuracy(const BrdfFunction& candidate, const BrdfFunction& truth,
                                const std::vector<DirectionPair>& pairs, double theta_cutoff);

}  // namespace brdfmap
