// The state the fit pipeline (fitter.cpp) passes from stage to stage: the options and samples
// fixed for the whole fit, the grid of d, the diagnostics every stage appends to, and the
// candidate being fitted (FitCandidate: its parameters, lobe normalisers, convergence and
// typed decisions, its noise estimate: the fit reports the kept candidate's). Alternatives (the closed-form profile against the mixture, GGX against the
// free tail, the noise-weighted refit) are separate candidates chosen by one rule
// (candidate_selection.h); nothing is saved and restored by hand.
#pragma once

#include <chrono>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include "fit/closed_form_fit.h"
#include "fit/em_fitter.h"
#include "fit/fit_decisions.h"
#include "fit/fitter.h"
#include "fit/ggx_refinement.h"
#include "fit/observed_distribution.h"
#include "fit/prepared_sample.h"
#include "fit/sample_directions.h"
#include "fit/sample_values.h"
#include "model/lobe.h"
#include "model/measured_response.h"

namespace brdfmap {

using FitClock = std::chrono::steady_clock;

/// FitProgress::objective of a stage without one.
constexpr double kNoObjective = std::numeric_limits<double>::quiet_NaN();

double seconds_since(FitClock::time_point start);

/// Seconds spent per stage across the outer iterations (FitDiagnostics::timings_seconds).
struct StageTimes {
  double binning = 0.0, em = 0.0, closed_form = 0.0, shadowing = 0.0, fresnel = 0.0;
};

/// The current lobe (model/lobe.h) of the candidate; empty before the first fit.
struct LobeModel {
  std::optional<Lobe> lobe;

  /// 4 g(k1) g(k2) / <h.n>: the factor turning a specular value / F into p(h). Before the
  /// first fit, the sharp-lobe limit g(k) = (k.n) <h.n> with <h.n> = 1.
  double inverse_factor(const PreparedSample& s) const;
  /// K = p <h.n> / (4 g g), the specular value divided by F.
  double lobe_factor(const PreparedSample& s) const;
  /// inverse_factor of every sample, g computed once per distinct direction (`directions` are
  /// those of `samples`; when they are not, per sample).
  std::vector<double> inverse_factors(const std::vector<PreparedSample>& samples,
                                      const SampleDirections& directions) const;
  /// lobe_factor of every sample, g and p computed once per distinct direction.
  std::vector<double> lobe_factors(const std::vector<PreparedSample>& samples,
                                   const SampleDirections& directions) const;
};

/// One candidate model and the working state of the outer loop that fits it.
struct FitCandidate {
  FitParameters params;
  std::vector<LobeModel> lobes;  ///< the current density of each lobe with its normalisers
  std::vector<EmState> states;  ///< the mixture's EM state per lobe
  std::vector<double> predictions;  ///< the model at the samples after the last iteration
  bool converged = false;
  double last_change = std::numeric_limits<double>::infinity();
  bool ggx_taken = false;  ///< the result is the GGX refinement's (its convergence is reported)
  int outer_iterations = 0;
  // The closed form's memory across its iterations.
  std::vector<ClosedFormFit> closed_fits;  ///< the previous closed-form fit per lobe
  bool ratio_refined = false;  ///< the axes' ratio was searched over its whole range once
  std::vector<bool> angle_settled;  ///< per lobe: the axes' angle stopped moving
  bool linear_rise_tried = false;  ///< auto: the closed form searched with n = 1 too
  /// The amplitude's tie chosen by the last closed-form iteration (for the GGX refinement).
  RiseTie amplitude_tie = RiseTie::per_channel;
  bool amplitude_ratio_free = false;
  AmplitudeDecision amplitude;  ///< how the candidate's amplitude was fitted
  /// The closed form's tail index (ggx_stage.h) with its noise refit; none for the mixture.
  TailDecision tail;
  NoiseDiagnostics noise;  ///< the noise its GGX refinement estimated (noise_refit_stage.h)
};

struct FitState {
  FitState(const BrdfTable& table, const FitOptions& options, const ProgressCallback& progress);

  const BrdfTable& table;
  const FitOptions opt;  ///< quality preset resolved
  const ProgressCallback& progress;
  const FitClock::time_point start;
  const bool elliptical;
  const bool schlick;
  const int lobe_count;  ///< 3 with a lobe per channel, else 1

  std::vector<PreparedSample> samples;  ///< observed samples above the horizon
  /// The instrument's calibrated lens (lens_calibration, log_ratio_stage.h): `samples` read
  /// through it (their outgoing directions corrected), the identity when there is none.
  MeasuredResponse lens;
  SampleDirections directions;  ///< the samples' distinct k1, k2 and h
  std::vector<double> incidence_azimuths;  ///< phi_i of the samples with theta_i > 0
  /// rho_d of the table's robust separation (diffuse_separation.h): the fit's start and the
  /// verdict's measured floor (quality_verdict.h), estimated once.
  Rgb measured_floor{0.0, 0.0, 0.0};
  DistributionGrid grid;
  EmSettings settings;
  bool rotated = false;  ///< slope/disk/elliptical: the axes found from the first binning
  bool resolution_noted = false;
  /// The elliptical form's isotropy decision (lobe_orientation.h); empty for the other forms.
  std::optional<IsotropyDecision> isotropy;
  ProfileDecision profile;  ///< the elliptical form's profile (profile_selection.h)
  StageTimes times;
  FitDiagnostics diag;  ///< the log of the whole fit, every candidate's work included
  FitCandidate model;  ///< the candidate being fitted
  /// The values of the last model compared with the samples (sample_values.h): the weighted
  /// error, the noise estimate, the observed quality and the log-ratio stage read them.
  mutable SampleValues values;
  /// The part of the whole fit the current pass covers: under profile auto the closed form,
  /// the mixture and (when it is kept) the rest of the mixture run one after the other, and the
  /// fraction reported must not go back.
  double pass_start = 0.0, pass_span = 1.0;

  /// Reports progress; throws Cancelled when the callback asks to stop.
  void report(const char* stage, int outer, int inner, double objective, double fraction) const;
  /// Density estimate p(h) of one sample for lobe l with the current model (the lobe's
  /// channels' specular residual over the sum of their amplitudes).
  double density_estimate(const PreparedSample& s, int l) const;
  /// The same with the sample's inverse factor given (LobeModel::inverse_factors).
  double density_estimate(const PreparedSample& s, int l, double inverse_factor) const;
  /// Weighted squared error of a model over the samples (cos^2 weights), over the weighted
  /// sum of values^2: the measure the closed form and the GGX refinement minimise.
  double weighted_error(const FitParameters& candidate) const;
  /// A fresh candidate at rho_d from the separation and the first amplitude.
  FitCandidate fresh_candidate(const FitParameters& start_params) const;
};

}  // namespace brdfmap
