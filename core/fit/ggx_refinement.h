// The GGX refinement of a closed-form lobe (docs/method.md 2.5.2). The Student-t profile
// (closed_form_fit.h) contains GGX as its tail index nu = 1; GGX with Smith masking is the
// microfacet model most measured gloss is described by, and the one renderers take. This step
// fits that member exactly: the roughness (alpha_x, alpha_y) and the axes' angle phi0 (one
// alpha for an isotropic lobe) by Levenberg-Marquardt on the per-sample residuals, every
// trial with its own density and normalisers g -- nothing is held from an earlier iteration
// and nothing is tabulated (the GGX density and g are elementary: model/model_parameters.h,
// is_ggx_profile). rho_d and the amplitude are linear for given roughness and are solved by
// least squares inside each trial (normal equations solved by LDLT after a diagonal scaling,
// with one step of iterative refinement; variable projection); a shared rise ratio r
// (b_c = r (1 - a_c)) is refined with the roughness.
//
// The residual is sqrt(w) (f - value) per sample and channel, w = cos^2 theta_i (the accuracy
// metric's weight); on samples of an exact GGX it converges to rounding. The fitter keeps the
// result only when its weighted error is not clearly above the free Student-t's (ggx_stage.cpp,
// kGgxTolerance): a lobe with another tail (Ward, Beckmann-like) keeps its own nu.
#pragma once

#include <limits>
#include <vector>

#include "fit/prepared_sample.h"
#include "fit/sample_directions.h"
#include "math/conventions.h"

namespace brdfmap {

/// How the amplitude F_c = a_c + b_c (1 - k1.h)^n is tied across channels.
enum class RiseTie {
  ratio,       ///< b_c = r (1 - a_c) with one r for all channels (r = 1: Schlick's form)
  per_channel, ///< a_c and b_c free in every channel
};

struct GgxRefinementSettings {
  bool isotropic = true;        ///< one alpha, no angle (exactly rotation invariant)
  double rise_exponent = 5.0;   ///< n
  RiseTie tie = RiseTie::ratio;
  bool refine_ratio = false;    ///< RiseTie::ratio: refine r (else r = start_ratio)
  bool bounded = false;         ///< F <= 1 required (AmplitudeMode::bounded)
  Rgb rho_d_max{1.0, 1.0, 1.0};
  int max_iterations = 30;
  /// Screening (a table large enough for the subset stage, see refine_ggx): when the subset's
  /// error exceeds this (same measure as GgxRefinement::error) the full stage is skipped and
  /// the result is not valid (`screened_out`). Infinite: never.
  double screen_error = std::numeric_limits<double>::infinity();
};

struct GgxRefinementStart {
  double alpha_x = 0.1, alpha_y = 0.1, phi0 = 0.0;
  double ratio = 1.0;  ///< r of RiseTie::ratio
};

struct GgxRefinement {
  double alpha_x = 0.1, alpha_y = 0.1, phi0 = 0.0;
  double ratio = 1.0;
  Rgb rho_d{}, normal{}, rise{};  ///< rho_d,c, a_c, b_c
  /// Weighted squared error over the weighted sum of values^2 (closed_form_fit.h's measure).
  double error = 0.0;
  int iterations = 0;
  /// Relative RMS change of the weighted predictions in the last iteration on all samples,
  /// ||sqrt(w) (f_after - f_before)|| / ||sqrt(w) value||: 0 when that iteration found no
  /// step worth taking (converged), else the last step's size (the iteration limit stopped it).
  double last_change = 0.0;
  /// The subset's error was above GgxRefinementSettings::screen_error: not refined further.
  bool screened_out = false;
  /// False when no trial gave a valid model: a negative rho_d or amplitude, F above 1 while
  /// bounded, or a non-finite residual.
  bool valid = false;
};

/// GGX starting roughness with the same curvature at the peak as a Student-t lobe of axes
/// alpha and shape (beta, nu): (1 + beta s / nu)^-(nu + 1) ~ 1 - beta (nu + 1) / nu s.
double ggx_alpha_from_student_t(double alpha, double beta, double nu);

/// Reads k1, k2, h, cos_d, weight and value of every sample. `weights`, when not empty, holds
/// one weight per sample in place of PreparedSample::weight (the noise-weighted refit,
/// noise_model.h); GgxRefinement::error is then in those weights. `directions`, when given, are
/// sample_directions(samples) (the fit's, found once): else the refinement groups them itself.
GgxRefinement refine_ggx(const std::vector<PreparedSample>& samples, const GgxRefinementStart& start,
                         const GgxRefinementSettings& settings, const std::vector<double>& weights = {},
                         const SampleDirections* directions = nullptr);

}  // namespace brdfmap
