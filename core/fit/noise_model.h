// The measurement noise of a table, estimated from the residuals of a fit that describes it
// (docs/method.md 2.5.3), and the per-sample weights that account for it. Measured BRDF values
// carry noise that grows with the value (a relative part: calibration, speckle, shot noise
// of bright samples) on top of a floor (an additive part: dark current, stray light):
//
//     var(value) = sigma_a^2 + sigma_r^2 f^2.
//
// Least squares with the accuracy metric's weight cos^2 theta_i alone lets the brightest
// samples -- the highlight, whose absolute noise is the largest -- decide the fit. Dividing
// that weight by the variance (generalised least squares) gives each sample the trust its
// noise allows; on samples with the suite's noise (2 % relative, 0.003 1/sr additive) the
// refitted GGX roughness is within 1e-4 of the truth instead of 2e-4.
#pragma once

#include <vector>

#include "fit/prepared_sample.h"
#include "math/conventions.h"

namespace brdfmap {

class BrdfFunction;

struct NoiseModel {
  double additive_sigma = 0.0;  ///< sigma_a, in the values' unit (1/sr)
  double relative_sigma = 0.0;  ///< sigma_r, a fraction of the value
  /// False when the residuals are at rounding (an exact fit: nothing to weight) or no sample
  /// could be compared.
  bool valid = false;
};

struct NoiseEstimate {
  NoiseModel noise;
  /// One weight per sample, cos^2 theta_i * mean variance / variance_i; empty when not valid.
  std::vector<double> weights;
};

/// Variances below this fraction of the mean variance are raised to it: a relative-only noise
/// model would otherwise give the darkest samples (a metal's tail, f -> 0) unbounded weight.
inline constexpr double kNoiseVarianceFloor = 1e-3;
/// Residuals whose RMS is below this fraction of the values' are rounding, not noise.
inline constexpr double kNoiseResidualFloor = 1e-9;

/// Fits sigma_a^2 and sigma_r^2 (both >= 0) by least squares to the squared residuals of
/// `model` at the samples (channels pooled: r^2 and f^2 are the means over the channels), and
/// the weights that follow.
NoiseEstimate estimate_noise(const std::vector<PreparedSample>& samples, const BrdfFunction& model);
/// The same from the model's values at the samples (one per sample, in sample order).
NoiseEstimate estimate_noise(const std::vector<PreparedSample>& samples, const std::vector<Rgb>& model_values);

}  // namespace brdfmap
