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
  if (!lobe || !lobe->has_mass()) return 4.0 * s.k1.z * s.k2.z;
  // The closed form takes the directions (no sine or cosine), the table the angles (no
  // arc tangent).
  const ShadowingTable& shadowing = lobe->shadowing();
  if (shadowing.closed_form()) return lobe->inverse_factor(shadowing.g(s.k1), shadowing.g(s.k2));
  return lobe->inverse_factor(shadowing.g_at(s.theta_i, s.phi_i), shadowing.g_at(s.theta_o, s.phi_o));
}

double LobeModel::lobe_factor(const PreparedSample& s) const {
  if (!lobe || !lobe->has_mass()) return 0.0;
  const double value = Lobe::factor_from_inverse(lobe->density().evaluate_fast(s.h), inverse_factor(s));
  return std::isfinite(value) ? value : 0.0;
}

std::vector<double> LobeModel::inverse_factors(const std::vector<PreparedSample>& samples,
                                               const SampleDirections& directions) const {
  std::vector<double> out(samples.size());
  const bool matching = directions.k1.of_sample.size() == samples.size() &&
                        directions.k2.of_sample.size() == samples.size();
  // Only the closed form takes the directions; the table's angles are per sample as before.
  if (!matching || !lobe || !lobe->has_mass() || !lobe->shadowing().closed_form()) {
    for (std::size_t i = 0; i < samples.size(); ++i) out[i] = inverse_factor(samples[i]);
    return out;
  }
  const ShadowingTable& shadowing = lobe->shadowing();
  auto g = [&](const Vec3& k) { return shadowing.g(k); };
  const std::vector<double> g1 = directions.k1.evaluate(g), g2 = directions.k2.evaluate(g);
  for (std::size_t i = 0; i < samples.size(); ++i) {
    out[i] = lobe->inverse_factor(g1[static_cast<std::size_t>(directions.k1.of_sample[i])],
                                  g2[static_cast<std::size_t>(directions.k2.of_sample[i])]);
  }
  return out;
}

std::vector<double> LobeModel::lobe_factors(const std::vector<PreparedSample>& samples,
                                            const SampleDirections& directions) const {
  std::vector<double> out(samples.size(), 0.0);
  if (!lobe || !lobe->has_mass()) return out;
  if (directions.h.of_sample.size() != samples.size()) {
    for (std::size_t i = 0; i < samples.size(); ++i) out[i] = lobe_factor(samples[i]);
    return out;
  }
  const std::vector<double> inverse = inverse_factors(samples, directions);
  const MicrofacetDensity& density = lobe->density();
  const std::vector<double> p = directions.h.evaluate([&](const Vec3& h) { return density.evaluate_fast(h); });
  for (std::size_t i = 0; i < samples.size(); ++i) {
    const double value = Lobe::factor_from_inverse(p[static_cast<std::size_t>(directions.h.of_sample[i])], inverse[i]);
    out[i] = std::isfinite(value) ? value : 0.0;
  }
  return out;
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
  return density_estimate(s, l, model.lobes[l].inverse_factor(s));
}

double FitState::density_estimate(const PreparedSample& s, int l, double inverse_factor) const {
  double residual = 0.0, amplitude = 0.0;
  // FitParameters::amplitude per channel, its rise term computed once: the same numbers.
  const FitParameters& params = model.params;
  const double rise = rise_term(s.cos_d, params.fresnel_exponent);
  for (int c = 0; c < 3; ++c) {
    if (lobe_count == 3 && c != l) continue;
    residual += s.value[c] - params.rho_d[c] / kPi;
    amplitude += params.fresnel_r0[c] + params.fresnel_rise[c] * rise;
  }
  // Guard: F >= a >= 0; a zero amplitude carries no information about p.
  return amplitude > 1e-12 ? residual * inverse_factor / amplitude : 0.0;
}

double FitState::weighted_error(const FitParameters& candidate) const {
  const std::vector<Rgb>& predicted = values.of(candidate, samples, &directions);
  double error = 0.0, norm = 0.0;
  for (std::size_t i = 0; i < samples.size(); ++i) {
    const PreparedSample& s = samples[i];
    const Rgb& f = predicted[i];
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
