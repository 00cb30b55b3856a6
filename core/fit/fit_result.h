// Value types of a finished fit: every parameter, the options used and diagnostics.
#pragma once

#include <map>
#include <string>
#include <vector>

#include "fit/fit_decisions.h"
#include "fit/fit_options.h"
#include "model/model_parameters.h"
#include "fit/fit_quality.h"
#include "fit/quality_verdict.h"
#include "fit/real_data_refinement.h"
#include "math/conventions.h"

namespace brdfmap {


enum class FitStatus { converged, iteration_cap, failed };
const char* to_string(FitStatus status);

/// The noise the GGX refinement estimated from its residuals and weighted by
/// (fit/noise_model.h): var = additive_sigma^2 + relative_sigma^2 f^2.
struct NoiseDiagnostics {
  bool estimated = false;  ///< the model was estimated (noise weighting auto, residuals above rounding)
  bool weighted = false;   ///< the lobe was refitted with the noise weights (the result is that fit)
  double additive_sigma = 0.0;  ///< 1/sr
  double relative_sigma = 0.0;  ///< fraction of the value
};

struct FitDiagnostics {
  FitStatus status = FitStatus::failed;
  std::string reason;                  ///< why it failed or stopped; empty when converged
  int outer_iterations = 0;
  int inner_iterations = 0;            ///< total over all outer iterations
  std::vector<double> objective_trace; ///< MAP objective (eq. 20) after each inner iteration
  std::map<std::string, double> timings_seconds;  ///< per stage: "diffuse", "binning", "em", ...
  std::vector<std::string> notes;      ///< e.g. "R_s of channel r left the metal range"
  std::size_t observed_samples = 0;
  std::size_t missing_samples = 0;
  /// What each stage decided, as data; the *_reason strings below are rendered from it
  /// (fit_reasons.h). Not part of fit.json (the reasons are): empty in a result read back.
  FitDecisions decisions;
  /// Whether the fitted density is rotation invariant about the normal, and why.
  bool isotropic = false;
  std::string isotropy_reason;
  /// Which profile the elliptical form kept, and why (empty for the other forms).
  std::string profile_reason;
  /// Closed-form profile: whether the lobe was refined as GGX (nu = 1) or kept its own nu, and
  /// why (both weighted errors under tail index auto).
  std::string tail_reason;
  /// How the amplitude's rise was fitted: per channel, or tied across channels (closed-form
  /// profile), and why.
  std::string amplitude_reason;
  /// True when some channel's amplitude lets F exceed 1 by more than 5 % (a_c or a_c + b_c above
  /// 1.05; a Schlick lobe refitted from noisy data lands within a few percent of 1): the lobe
  /// reflects more than a perfect mirror's microfacets would (a scaled table, or a lobe shape
  /// the density cannot represent). Always false with AmplitudeMode::bounded.
  bool amplitude_exceeds_bound = false;
  /// The noise estimated from the GGX refinement's residuals (not estimated otherwise).
  NoiseDiagnostics noise;
  /// How well the fitted BRDF reproduces the observed samples (fit_quality.h).
  FitQuality quality;
  /// The robust log-ratio stage (real_data_refinement.h): what it compared, whether its model
  /// was kept, and the samples its loss down-weights.
  LogRatioStageReport log_ratio;
  /// The diffuse check, the amplitude bound and the log ratio on the fit's rows (quality_verdict.h).
  QualityVerdict verdict;
};

struct FitResult {
  FitParameters parameters;
  FitOptions options;  ///< the options actually used (preset values resolved)
  FitDiagnostics diagnostics;
};

}  // namespace brdfmap
