// The fit verdict (quality_verdict.h).
#include "fit/quality_verdict.h"

#include <algorithm>
#include <sstream>

#include "fit/diffuse_separation.h"
#include "table/brdf_table.h"

namespace brdfmap {

namespace {
constexpr const char* kChannelNames[3] = {"r", "g", "b"};
// F above 1 by less than this is rounding of a bounded fit.
constexpr double kAmplitudeRounding = 1e-9;
}  // namespace

QualityVerdict judge_fit(const BrdfTable& table, const FitParameters& parameters, const FitQuality& quality) {
  QualityVerdict v;
  v.measured_floor = estimate_diffuse_albedo(table);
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
