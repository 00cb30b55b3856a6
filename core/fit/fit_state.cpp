#include "fit/fit_state.h"

#include <cmath>

#include "fit/fit_options.h"
#include "math/errors.h"
#include "model/fitted_brdf.h"

namespace brdfmap {

double seconds_since(FitClock::time_point start) {
  return std::chrono::duration<double>(FitClock::now() - start).count();
}

double LobeModel::inverse_factor(const PreparedSample& s) const {
  if (!shadowing || !(shadowing->mean_cosine() > 0.0)) return 4.0 * s.k1.z * s.k2.z;
  // The closed form takes the directions (no sine or cosine), the table the angles (no
  // arc tangent).
  if (shadowing->closed_form()) {
    return 4.0 * shadowing->g(s.k1) * shadowing->g(s.k2) / shadowing->mean_cosine();
  }
  return 4.0 * shadowing->g_at(s.theta_i, s.phi_i) * shadowing->g_at(s.theta_o, s.phi_o) /
         shadowing->mean_cosine();
}

double LobeModel::lobe_factor(const PreparedSample& s) const {
  if (!density || !shadowing || !(shadowing->mean_cosine() > 0.0)) return 0.0;
  const double value = density->evaluate_fast(s.h) / inverse_factor(s);
  return std::isfinite(value) ? value : 0.0;
}

FitState::FitState(const BrdfTable& table_in, const FitOptions& options, const ProgressCallback& progress_in)
    : table(table_in),
      opt(resolve_quality_preset(options)),  // throws InvalidArgument
      progress(progress_in),
      start(FitClock::now()),
      elliptical(opt.density_form == DensityForm::elliptical),
      schlick(opt.amplitude == AmplitudeMode::schlick),
      lobe_count(opt.per_channel_lobe ? 3 : 1) {}

void FitState::report(const char* stage, int outer, int inner, double objective, double fraction) const {
  if (!progress) return;
  FitProgress p{stage, outer, inner, objective, pass_start + pass_span * std::clamp(fraction, 0.0, 1.0)};
  if (!progress(p)) throw Cancelled("fit cancelled by the progress callback");
}

double FitState::density_estimate(const PreparedSample& s, int l) const {
  double residual = 0.0, amplitude = 0.0;
  for (int c = 0; c < 3; ++c) {
    if (lobe_count == 3 && c != l) continue;
    residual += s.value[c] - model.params.rho_d[c] / kPi;
    amplitude += model.params.amplitude(c, s.cos_d);
  }
  // Guard: F >= a >= 0; a zero amplitude carries no information about p.
  return amplitude > 1e-12 ? residual * model.lobes[l].inverse_factor(s) / amplitude : 0.0;
}

double FitState::weighted_error(const FitParameters& candidate) const {
  const FittedBrdf brdf(candidate);
  double error = 0.0, norm = 0.0;
  for (const PreparedSample& s : samples) {
    const Rgb f = *brdf.evaluate(s.k1, s.k2);
    for (int c = 0; c < 3; ++c) {
      error += s.weight * (f[c] - s.value[c]) * (f[c] - s.value[c]);
      norm += s.weight * s.value[c] * s.value[c];
    }
  }
  return norm > 0.0 ? error / norm : 0.0;
}

FitCandidate FitState::fresh_candidate(const FitParameters& start_params) const {
  FitCandidate candidate;
  candidate.params = start_params;
  candidate.lobes.resize(lobe_count);
  candidate.states.resize(lobe_count);
  candidate.predictions.assign(samples.size(), 0.0);
  return candidate;
}

}  // namespace brdfmap
