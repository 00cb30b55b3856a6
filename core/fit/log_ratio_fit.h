// A robust fit of the GGX-plus-body model to measured values by their log ratio (issue: real
// measurements). The residual of sample j, channel c is the log ratio a viewer sees,
//
//   r = ln((f + epsilon) / (m + epsilon)),   m the measured value clamped at 0,
//
// so the dark diffuse body, most of a rendered sphere, counts as much as the bright peak, and
// the relative noise of a measurement is one scale for every sample; epsilon (1e-3 1/sr, below a
// paint's darkest body) keeps dropouts and zeros finite. The loss is robust (robust_loss.h):
// samples far off the model -- an instrument artifact, a corrupted column -- are down-weighted.
//
// The model: an isotropic GGX lobe of roughness alpha (Smith masking; the elliptical
// closed-form profile at nu = 1, model_parameters.h ggx_lobe), the amplitude
// F_c = a_c + (g_c - a_c) (1 - k1.h)^5 with a_c, g_c in [0, 1] when bounded (F <= 1 at every
// angle: a surface does not reflect more than a mirror's facets), and the body reflection
// (model/body_reflection.h) lambert or coated with grazing strength s in [0, 1]; rho_d,c is
// bounded below by a floor the caller sets (the diffuse cannot collapse onto the lobe's tail).
// 3 x 3 + 2 numbers. Minimised by Levenberg-Marquardt with iteratively reweighted least squares
// and steps projected onto the bounds.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <vector>

#include "fit/prepared_sample.h"
#include "fit/response_samples.h"
#include "fit/robust_loss.h"
#include "math/conventions.h"
#include "model/model_parameters.h"

namespace brdfmap {

struct LogRatioSettings {
  RobustLoss loss = RobustLoss::soft_l1;
  double delta = 0.3;     ///< scale of the robust loss, in log-ratio units
  double epsilon = 1e-3;  ///< offset of the log ratio, in the values' unit (1/sr)
  BodyKind body = BodyKind::coated;
  bool bounded = true;    ///< F <= 1 at every angle (a_c, g_c <= 1)
  Rgb rho_d_floor{0.0, 0.0, 0.0};  ///< lower bound of rho_d per channel
  /// When not null: the lobe's value at unit amplitude per sample (index as `samples`), held
  /// fixed in place of the GGX lobe (alpha is then not fitted): the pipeline's own lobe shape
  /// with its body and amplitude refitted (real_data_refinement.h).
  const std::vector<double>* fixed_lobe = nullptr;
  /// When not null: the samples as the instrument's response reads them (response_samples.h);
  /// the lobe of a spread sample is its nodes' weighted mean (the amplitude taken at the
  /// sample's own k1.h). A fixed_lobe is then the caller's, already read through it.
  const ResponseSamples* response = nullptr;
  /// Also fit the sample's tilt (model/measured_response.h): the normal's x and y within
  /// +-kMaxTilt, the values compared with the model in the tilted frame (not with a fixed_lobe).
  bool fit_tilt = false;
  /// One Fresnel rise g_c - a_c for every channel (fit/shared_rise.h); a_c stay per channel.
  bool shared_rise = false;
  /// One amplitude a + (g - a) q for every channel (fit/shared_rise.h: neutral); overrides
  /// shared_rise.
  bool neutral_amplitude = false;
  double rho_d_ceiling = 1.0;      ///< upper bound of rho_d (an albedo)
  int max_iterations = 60;
};

/// The model's parameters in the fit's coordinates.
struct LogRatioModel {
  double alpha = 0.1;
  double grazing = 0.0;  ///< s; 0 for lambert
  Rgb rho_d{0.0, 0.0, 0.0};
  Rgb normal{0.04, 0.04, 0.04};   ///< a_c = F_c at k1.h = 1
  Rgb grazing_amplitude{1.0, 1.0, 1.0};  ///< g_c = F_c at k1.h = 0
  BodyKind body = BodyKind::coated;
  double tilt_x = 0.0, tilt_y = 0.0;  ///< the sample normal's x, y (fit_tilt; else 0)
  /// When not empty, the lobe(s) in place of the GGX lobe of roughness alpha (a fixed shape).
  std::vector<DensityParameters> lobes;

  /// The FitParameters of this model: one GGX lobe, fresnel_r0 = a, fresnel_rise = g - a,
  /// exponent 5, the body, and the tilt in response. FittedBrdf evaluates them as value() does
  /// (in the sample's frame).
  FitParameters to_parameters() const;
  /// f_c at one sample (closed form: D G1 G1 F / (4 cos theta_i cos theta_o) + body), or with
  /// `lobe` (the lobe's value at unit amplitude) in place of the GGX term when it is >= 0.
  Rgb value(const PreparedSample& s, double lobe = -1.0) const;
  /// f_c from the body factor B, the lobe at unit amplitude and q = (1 - k1.h)^5: value()'s
  /// and the tilt fit's one formula.
  Rgb channels(double body_factor, double lobe, double q) const;
};

struct LogRatioFit {
  LogRatioModel model;
  double loss = 0.0;  ///< mean robust loss per value at the end
  int iterations = 0;
  bool converged = false;  ///< stopped because no step lowered the loss (not the iteration cap)
  bool valid = false;  ///< false when no finite model was found
};

/// Fits the model to `samples` from `start` (its alpha, rho_d and amplitude are clamped into the
/// bounds first). Only samples with index in `use` (all when empty) enter.
LogRatioFit fit_log_ratio(const std::vector<PreparedSample>& samples, const std::vector<std::size_t>& use,
                          const LogRatioModel& start, const LogRatioSettings& settings);

/// The body factor B of the log-ratio fits at one sample and its derivative in s (0 for
/// lambert, whose B is exactly 1): coated (1 - s q_i)(1 - s q_o) with q = (1 - cos)^5, shadowed
/// 1 - s (1 - cos_i)(1 - cos_o) (model/body_reflection.h). One place for the fits' Jacobians and
/// values (log_ratio_fit.cpp, log_ratio_profile.cpp).
struct BodyTerm {
  double factor = 1.0;
  double slope = 0.0;  ///< d factor / d s
};
BodyTerm body_term(BodyKind body, double grazing, double cos_i, double cos_o);

/// ln((f + epsilon) / (m + epsilon)) with both clamped at 0.
inline double log_ratio(double f, double m, double epsilon) {
  return std::log((std::max(f, 0.0) + epsilon) / (std::max(m, 0.0) + epsilon));
}

}  // namespace brdfmap
