#include "fit/outer_loop.h"

#include <array>
#include <cmath>

#include "fit/amplitude_stage.h"
#include "fit/density_binning.h"
#include "fit/lobe_orientation.h"

namespace brdfmap {

namespace {

/// Relative RMS change of the model's predictions at the samples since the last iteration
/// (squared change and squared norm, cos^2 weighted); stores the new predictions.
std::pair<double, double> prediction_change(FitState& state, const std::vector<double>& lobe_values) {
  const int lobe_count = state.lobe_count;
  FitCandidate& model = state.model;
  const FitParameters& params = model.params;
  // What FitParameters::amplitude computes, its rise term once per sample and rho_d / pi once
  // per channel: the same numbers.
  std::array<double, 3> diffuse{};
  for (int c = 0; c < 3; ++c) diffuse[c] = params.rho_d[c] / kPi;
  double change = 0.0, norm = 0.0;
  for (std::size_t i = 0; i < state.samples.size(); ++i) {
    const PreparedSample& s = state.samples[i];
    const double rise = rise_term(s.cos_d, params.fresnel_exponent);
    double predicted = 0.0;
    for (int c = 0; c < 3; ++c) {
      const double k = lobe_values[i * lobe_count + (lobe_count == 3 ? c : 0)];
      predicted += diffuse[c] + k * (params.fresnel_r0[c] + params.fresnel_rise[c] * rise);
    }
    change += (predicted - model.predictions[i]) * (predicted - model.predictions[i]) * s.weight;
    norm += predicted * predicted * s.weight;
    model.predictions[i] = predicted;
  }
  return {change, norm};
}

}  // namespace

std::optional<std::string> run_outer_loop(FitState& state, ShapeStage& shape, int max_outer) {
  FitCandidate& model = state.model;
  const bool closed_form = shape.shape() == ProfileShape::student_t;
  model.converged = false;
  model.last_change = INFINITY;
  const int outer_before = model.outer_iterations;
  if (!state.rotated && state.opt.density_form != DensityForm::separable) {
    // The axes from a first binning on the unrotated grid; d is then binned again on the
    // rotated one (the orientation is not an outer iteration).
    model.outer_iterations = outer_before + 1;
    state.report("binning", 1, 0, kNoObjective, 0.0);
    const FitClock::time_point t = FitClock::now();
    orient_lobe(state, bin_distributions(state));
    state.times.binning += seconds_since(t);
  }
  for (int outer = 1; outer <= max_outer; ++outer) {
    model.outer_iterations = outer_before + outer;
    state.report("binning", outer, 0, kNoObjective, (outer - 1.0) / max_outer);
    FitClock::time_point t = FitClock::now();
    // The closed form is fitted to the samples themselves (closed_form_fit.h); d is binned
    // only for the first iteration's axes.
    const std::vector<ObservedDistribution> distributions =
        closed_form ? std::vector<ObservedDistribution>{} : bin_distributions(state);
    state.times.binning += seconds_since(t);

    t = FitClock::now();
    bool any_signal = false;
    for (int l = 0; l < state.lobe_count; ++l) {
      if (auto failure = shape.fit_lobe(state, l, outer, max_outer, distributions, any_signal)) return failure;
    }
    (closed_form ? state.times.closed_form : state.times.em) += seconds_since(t);
    if (!any_signal) {
      state.diag.notes.push_back("no specular signal above the diffuse level: the fit is purely diffuse");
    }

    t = FitClock::now();
    for (int l = 0; l < state.lobe_count; ++l) {
      model.lobes[l].lobe.emplace(model.params.lobes[l]);
    }
    state.times.shadowing += seconds_since(t);

    t = FitClock::now();
    const std::vector<double> lobe_values = fit_amplitude_stage(state, closed_form);
    const auto [change, norm] = prediction_change(state, lobe_values);
    state.times.fresnel += seconds_since(t);
    if (!std::isfinite(change) || !std::isfinite(norm)) {
      return "non-finite model predictions at outer iteration " + std::to_string(outer);
    }
    if (outer > 1 && norm > 0.0) model.last_change = std::sqrt(change / norm);
    if (outer > 1 && norm > 0.0 && model.last_change < state.opt.tolerance) {
      model.converged = true;
      break;
    }
    if (!any_signal) {
      model.last_change = 0.0;
      model.converged = true;
      break;
    }
  }
  return std::nullopt;
}

}  // namespace brdfmap
