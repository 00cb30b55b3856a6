// fit_brdf: the semi-parametric Ashikhmin-Shirley model fitted to a table (docs/method.md
// section 2) as a pipeline of stages, each in its own file, passing one FitState:
//   1. the observed samples above the horizon with their geometry (sample_preparation.h);
//   2. rho_d from the robust separation (diffuse_separation.h) and a first amplitude;
//   3. the profile (profile_selection.h): outer loops (outer_loop.h) that bin the density
//      estimates onto the grid of d (density_binning.h), orient the lobe and decide isotropy
//      once (lobe_orientation.h), fit the shape (shape_stage.h: the mixture by MAP-EM,
//      mixture_shape.h, or the closed-form profile, closed_form_shape.h), recompute <h.n> and g
//      and fit the amplitude (amplitude_stage.h) until the predictions settle;
//   4. the closed form's lobe refined as GGX (ggx_stage.h), then refitted with noise weights
//      (noise_refit_stage.h);
//   5. under profile auto the closed form and the mixture are candidates chosen by the one
//      rule of candidate_selection.h;
//   6. measurements: the robust log-ratio stage (log_ratio_stage.h: GGX, F <= 1, a body
//      reflection, soft-l1 on the log ratio), kept only when it predicts held-out samples
//      clearly better than the candidate of 3.-5.;
//   7. the notes, status, observed-sample quality and verdict of the kept model
//      (fit_completion.h).
// Tables whose values would overflow or underflow when squared are fitted scaled; a wavelength
// column that stays lobe-bright towards grazing (table/channel_artifact.h) is left out first.
#include "fit/fitter.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>
#include <sstream>
#include <string>

#include "fit/diffuse_separation.h"
#include "fit/fit_completion.h"
#include "fit/fit_reasons.h"
#include "fit/fit_state.h"
#include "fit/log_ratio_stage.h"
#include "fit/profile_selection.h"
#include "fit/response_samples.h"
#include "fit/sample_directions.h"
#include "fit/sample_preparation.h"
#include "math/errors.h"
#include "table/channel_artifact.h"

namespace brdfmap {

namespace {

/// Largest magnitude of the finite observed values the fit squares without trouble. Why: the
/// fit squares values (weights, moments, the objective); past about 1e154 the squares overflow
/// (a table of 1e154s "succeeded" with rho_d = 0) and below about 1e-154 they underflow.
constexpr double kLargestUnscaled = 1e50;
constexpr double kSmallestUnscaled = 1e-50;

double initial_r_s(FresnelRange range) { return range == FresnelRange::metal ? 0.7 : 0.05; }

/// The fit's result from its state (the kept candidate's parameters, the diagnostics).
FitResult result_of(FitState& state) {
  FitResult result;
  result.options = state.opt;
  result.parameters = state.model.params;
  state.diag.outer_iterations = state.model.outer_iterations;
  FitDiagnostics& diag = state.diag;
  // The kept candidate's own decisions and noise estimate, not those of a discarded one.
  diag.decisions = {state.isotropy, state.profile, state.model.tail, state.model.amplitude};
  diag.noise = state.model.noise;
  diag.isotropy_reason = isotropy_reason(state.isotropy, state.opt.density_form);
  diag.profile_reason = profile_reason(state.profile);
  diag.tail_reason = tail_reason(state.model.tail);
  diag.amplitude_reason = amplitude_reason(state.model.amplitude);
  result.diagnostics = diag;
  return result;
}

FitResult failed(FitState& state, const std::string& reason) {
  state.diag.status = FitStatus::failed;
  state.diag.reason = reason;
  state.diag.timings_seconds["total"] = seconds_since(state.start);
  return result_of(state);
}

/// The first grid of d: the 2-D forms start on their own, the elliptical form bins on a slope
/// grid first to find the lobe's principal axis and density estimates (lobe_orientation.h).
DistributionGrid initial_grid(const FitOptions& opt) {
  if (opt.density_form == DensityForm::separable) {
    return make_separable_grid(opt.theta_bins, opt.phi_bins, opt.phi_period);
  }
  const DensityForm form = opt.density_form == DensityForm::elliptical ? DensityForm::slope_space : opt.density_form;
  return make_rotated_grid(form, opt.theta_bins, opt.phi_bins, 0.0);
}

FitResult fit_in_range(const BrdfTable& table, const FitOptions& options, const ProgressCallback& progress) {
  FitState state(table, options, progress);  // throws InvalidArgument for invalid options
  FitDiagnostics& diag = state.diag;
  diag.observed_samples = table.observed_count();
  diag.missing_samples = table.missing_count();
  // 1. The samples.
  PreparedSamples prepared = prepare_samples(table);
  state.samples = std::move(prepared.samples);
  state.incidence_azimuths = std::move(prepared.incidence_azimuths);
  // An instrument whose lens is calibrated: every stage reads the corrected directions; the
  // log-ratio stage gets the recorded ones too (it may find the rows ask for another lens).
  state.lens.distortion = lens_calibration(state.opt, table.metadata);
  std::vector<PreparedSample> recorded;
  if (!state.lens.identity()) {
    recorded = state.samples;
    state.samples = corrected_samples(recorded, state.lens);
  }
  state.directions = sample_directions(state.samples);
  if (state.samples.empty()) return failed(state, "the table has no observed samples above the horizon");
  try {
    // 2. rho_d and the first amplitude.
    state.report("diffuse", 0, 0, kNoObjective, 0.0);
    const FitClock::time_point t = FitClock::now();
    FitParameters start;
    state.measured_floor = estimate_diffuse_albedo(table);
    start.rho_d = state.measured_floor;
    const double r_s0 = initial_r_s(state.opt.fresnel_range);
    start.set_schlick({r_s0, r_s0, r_s0});
    diag.timings_seconds["diffuse"] = seconds_since(t);
    state.model = state.fresh_candidate(start);
    state.grid = initial_grid(state.opt);
    place_samples(state.grid, state.samples, &state.directions.h);
    state.settings.max_iterations = state.opt.max_inner_iterations;
    state.settings.tolerance = 1e-9;
    state.settings.prior_weight = state.opt.missing_mode == MissingMode::em ? 0.0 : state.opt.prior_weight;
    state.settings.impute_missing = state.opt.missing_mode != MissingMode::prior;
    state.settings.printed_appendix_update = state.opt.printed_appendix_update;
    // 3.-5. The profile, its refinements and the choice between candidates.
    const ProfileOutcome profile = fit_profile(state);
    if (profile.failure) return failed(state, *profile.failure);
    // 6. The log-ratio stage; its model, when kept, replaces the candidate and its convergence.
    std::optional<FitQuality> quality = profile.quality;
    const bool one_azimuth = state.isotropy && state.isotropy->one_azimuth;
    const std::vector<PreparedSample>& stage_samples = recorded.empty() ? state.samples : recorded;
    if (apply_log_ratio_stage(stage_samples, state.opt, start.rho_d, one_azimuth, state.table.metadata,
                              state.model.params, diag, &state.values)) {
      state.model.converged = diag.log_ratio.converged;
      state.model.last_change = state.model.converged ? 0.0 : std::numeric_limits<double>::infinity();
      state.model.ggx_taken = false;
      state.model.amplitude.log_ratio_bounded = true;
      state.model.amplitude.log_ratio_neutral = diag.log_ratio.neutral_amplitude;
      if (state.isotropy) state.isotropy->log_ratio_isotropic = true;
      quality.reset();
    } else if (!state.lens.identity()) {
      state.model.params.response = state.lens;  // the pipeline's model, read through the lens
      quality.reset();
    }
    // 7. Notes, status, quality and verdict.
    complete_fit(state, quality);
    state.pass_start = 0.0;
    state.pass_span = 1.0;
    state.report("done", state.model.outer_iterations, 0,
                 diag.objective_trace.empty() ? kNoObjective : diag.objective_trace.back(), 1.0);
  } catch (const Cancelled&) {
    throw;
  } catch (const std::exception& e) {
    // Numerical trouble (e.g. a density the model classes reject) is a failed result.
    return failed(state, std::string("numerical failure: ") + e.what());
  }
  diag.timings_seconds["total"] = seconds_since(state.start);
  return result_of(state);
}

/// The fit.json note on the left-out column: how many samples, the largest run's place.
std::string artifact_note(const ChannelArtifact& artifact) {
  std::ostringstream note;
  note << artifact.samples.size() << " samples in " << artifact.runs.size()
       << " scan(s) are left out of the fit: one channel stays lobe-bright towards grazing while the others fall "
          "(an instrument's artifact, not reflectance), e.g. "
       << describe_longest_run(artifact)
       << " (the option instrument_artifacts keep, --instrument-artifacts keep, fits them)";
  return note.str();
}

/// fit_in_range, on the table scaled to a largest value of 1 where its squares would leave the
/// double range.
FitResult fit_scaled(const BrdfTable& table, const FitOptions& options, const ProgressCallback& progress) {
  double largest = 0.0;
  for (const BrdfSample& s : table.samples) {
    if (s.missing) continue;
    for (int c = 0; c < 3; ++c) {
      if (std::isfinite(s.value[c])) largest = std::max(largest, std::abs(s.value[c]));
    }
  }
  if (!(largest > kLargestUnscaled) && !(largest > 0.0 && largest < kSmallestUnscaled)) {
    return fit_in_range(table, options, progress);
  }
  // The model is linear in the values (rho_d / pi + F p, p a density): fit the table scaled to
  // a largest value of 1, then scale rho_d and the amplitude F back.
  BrdfTable scaled = table;
  for (BrdfSample& s : scaled.samples) {
    if (s.missing) continue;
    for (int c = 0; c < 3; ++c) s.value[c] /= largest;
  }
  FitResult result = fit_in_range(scaled, options, progress);
  FitDiagnostics& diag = result.diagnostics;
  std::ostringstream note;
  note << "the values were divided by their largest magnitude " << largest
       << " for the fit (squares of such values leave the double range); rho_d and the "
          "amplitude are scaled back, the objective trace is that of the scaled table";
  diag.notes.push_back(note.str());
  if (diag.status == FitStatus::failed) return result;
  FitParameters& params = result.parameters;
  for (int c = 0; c < 3; ++c) {
    params.rho_d[c] *= largest;
    params.fresnel_r0[c] *= largest;
    params.fresnel_rise[c] *= largest;
    if (!std::isfinite(params.rho_d[c]) || !std::isfinite(params.fresnel_r0[c]) ||
        !std::isfinite(params.fresnel_rise[c])) {
      diag.status = FitStatus::failed;
      diag.reason = "the fitted diffuse albedo or amplitude scaled back to the table's values "
                    "leaves the double range (largest value " + std::to_string(largest) + ")";
      return result;
    }
  }
  // A bounded amplitude is bounded for the scaled table: the flag is about the physics.
  if (result.options.amplitude != AmplitudeMode::bounded) check_amplitude_bound(params, diag);
  return result;
}

}  // namespace

FitResult fit_brdf(const BrdfTable& table, const FitOptions& options,
                   const ProgressCallback& progress) {
  if (options.instrument_artifacts == InstrumentArtifacts::exclude) {
    const ChannelArtifact artifact = detect_channel_artifact(table);
    if (!artifact.samples.empty()) {
      FitResult result = fit_scaled(without_samples(table, artifact.samples), options, progress);
      result.diagnostics.notes.push_back(artifact_note(artifact));
      return result;
    }
  }
  return fit_scaled(table, options, progress);
}

}  // namespace brdfmap
