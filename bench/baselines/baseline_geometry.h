// Per-sample geometry shared by the baseline fitters: the observed samples of a BrdfTable with
// their directions, half vectors and cosines precomputed once, so that an optimiser that
// evaluates a model thousands of times per sample never recomputes trigonometry.
#pragma once

#include <vector>

#include "math/conventions.h"
// Why here: the baselines use core's Schlick term (argument order r0, cos), not a copy.
#include "model/fresnel.h"
#include "table/brdf_table.h"

namespace brdfmap::bench {

/// One observed sample prepared for fitting (local frame, core/math/conventions.h).
struct PreparedSample {
  Vec3 k1;             ///< unit direction to the light
  Vec3 k2;             ///< unit direction to the viewer
  Vec3 h;              ///< unit half vector
  double cos_theta_i = 0.0;
  double cos_theta_o = 0.0;
  double cos_k_h = 0.0;  ///< k1 . h (= k2 . h)
  Rgb value{0.0, 0.0, 0.0};
};

/// The observed (non-missing) samples of `table` with both directions strictly above the
/// horizon. A monochrome table (channel_count 1) is expanded to three equal channels.
/// Throws InvalidArgument when the table has no usable sample.
std::vector<PreparedSample> prepare_samples(const BrdfTable& table);

/// Channel mean (R + G + B) / 3: the "luminance" the shared lobe shape is extracted from.
inline double channel_mean(const Rgb& value) { return (value[0] + value[1] + value[2]) / 3.0; }

/// Least-squares fit of y ~ a + b * x with weights w, both coefficients constrained to be
/// >= 0 (the active-set solution of the 2-variable non-negative problem). Used to refit the
/// diffuse albedo and specular scale once a lobe shape is fixed.
struct NonNegativePair {
  double a = 0.0;
  double b = 0.0;
};
NonNegativePair fit_non_negative_pair(const std::vector<double>& x, const std::vector<double>& y,
                                      const std::vector<double>& w);

}  // namespace brdfmap::bench
