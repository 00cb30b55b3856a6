#include "fit/amplitude_stage.h"

#include <array>

#include "fit/candidate_selection.h"
#include "fit/fresnel_fit.h"

namespace brdfmap {

namespace {

/// Why the amplitude has its rise exponent.
RiseExponentChoice rise_exponent_choice(const FitOptions& opt, double exponent, bool closed_form, bool linear_tried) {
  if (opt.rise_exponent != RiseExponent::automatic) return RiseExponentChoice::requested;
  if (!closed_form) return RiseExponentChoice::mixture_schlick;
  if (opt.per_channel_lobe) return RiseExponentChoice::per_channel_schlick;
  if (!linear_tried) return RiseExponentChoice::linear_not_tried;
  return exponent == kLinearRiseExponent ? RiseExponentChoice::linear_better : RiseExponentChoice::schlick_kept;
}

/// The closed form's rise tied across channels, b_c = r (1 - a_c), unless the free rises fit
/// the samples clearly better (fresnel_fit.h, fit_shared_rise): far from grazing b is the
/// least determined number (plastic, noisy, goniometer layout: b_g 1.15 for 0.96, 8 % on a
/// held-out incidence). Records the tie in the candidate's amplitude decision.
void tie_rise(FitState& state, const std::array<AmplitudeAccumulator, 3>& accs,
                     const std::array<AmplitudeDiffuseFit, 3>& free_fits, double rise_exponent) {
  FitParameters& params = state.model.params;
  Rgb rho_d_max{};
  double free_error = 0.0;
  for (int c = 0; c < 3; ++c) {
    rho_d_max[c] = std::max(1.0, 2.0 * params.rho_d[c]);
    free_error += free_fits[c].amplitude.error;
  }
  const bool bounded = state.opt.amplitude == AmplitudeMode::bounded;
  SharedRiseFit shared = fit_shared_rise(accs, {0, 1, 2}, bounded, rho_d_max);
  // The simplest that fits: Schlick's rise (r = 1) if it is within the tolerance of the
  // shared one, the shared one if it is within the tolerance of the free rises.
  const SharedRiseFit schlick_rise = fit_shared_rise_at(accs, {0, 1, 2}, bounded, rho_d_max, 1.0);
  const bool is_schlick = rise_exponent == kSchlickRiseExponent && schlick_rise.valid && shared.valid &&
                          keeps_preferred(schlick_rise.error, shared.error, kSharedRiseTolerance);
  if (is_schlick) shared = schlick_rise;
  AmplitudeDecision& decision = state.model.amplitude;
  decision.free_error = free_error;
  state.model.amplitude_tie = RiseTie::per_channel;
  if (shared.valid && keeps_preferred(shared.error, free_error, kSharedRiseTolerance)) {
    state.model.amplitude_tie = RiseTie::ratio;
    state.model.amplitude_ratio_free = !is_schlick;
    for (int c = 0; c < 3; ++c) {
      params.rho_d[c] = shared.channels[c].rho_d;
      params.fresnel_r0[c] = shared.channels[c].amplitude.normal;
      params.fresnel_rise[c] = shared.channels[c].amplitude.rise;
    }
    decision.kind = is_schlick ? AmplitudeDecision::Kind::schlick_rise : AmplitudeDecision::Kind::shared_rise;
  } else {
    decision.kind = AmplitudeDecision::Kind::free_over_shared;
  }
  decision.tied_error = shared.error;
  decision.shared_ratio = shared.ratio;
}

}  // namespace

std::vector<double> fit_amplitude_stage(FitState& state, bool closed_form) {
  const FitOptions& opt = state.opt;
  FitCandidate& model = state.model;
  FitParameters& params = model.params;
  const int lobe_count = state.lobe_count;
  const bool schlick = state.schlick;
  std::vector<FresnelAccumulator> accumulators(3);
  std::array<AmplitudeAccumulator, 3> amplitude_accumulators{};
  std::vector<double> lobe_values(state.samples.size() * lobe_count);
  // The closed form chose the exponent with its shape; the mixture's is the requested one.
  if (!closed_form) {
    params.fresnel_exponent = opt.rise_exponent == RiseExponent::linear ? kLinearRiseExponent : kSchlickRiseExponent;
  }
  const double rise_exponent = params.fresnel_exponent;
  std::vector<std::vector<double>> factors(lobe_count);
  for (int l = 0; l < lobe_count; ++l) factors[l] = model.lobes[l].lobe_factors(state.samples, state.directions);
  for (std::size_t i = 0; i < state.samples.size(); ++i) {
    const PreparedSample& s = state.samples[i];
    for (int l = 0; l < lobe_count; ++l) lobe_values[i * lobe_count + l] = factors[l][i];
    const double rise = rise_term(s.cos_d, rise_exponent);
    for (int c = 0; c < 3; ++c) {
      const double k = lobe_values[i * lobe_count + (lobe_count == 3 ? c : 0)];
      if (schlick) {
        accumulators[c].add(s.value[c], k, rise, s.weight);
      } else {
        amplitude_accumulators[c].add(s.value[c], k, rise, s.weight);
      }
    }
  }
  std::array<AmplitudeDiffuseFit, 3> free_fits{};
  const bool bounded = opt.amplitude == AmplitudeMode::bounded;
  for (int c = 0; c < 3; ++c) {
    // rho_d stays at the robust separation's value: refitting it jointly with the amplitude
    // feeds back through the lobe (the residual's floor is already part of the binned d, so
    // the joint optimum lowers rho_d further and lets the grazing rise grow; measured on
    // noisy goniometer-like data: rho_d 0.234 -> 0.228, b 6.8 -> 10.2 for a truth of 0.25, 0).
    if (schlick) {
      const FresnelFit fit = fit_fresnel_and_diffuse(accumulators[c], opt.fresnel_range, false, params.rho_d[c]);
      params.rho_d[c] = fit.rho_d;
      params.fresnel_r0[c] = fit.r_s;
      params.fresnel_rise[c] = 1.0 - fit.r_s;
    } else if (closed_form) {
      // The closed form ties the lobe's tail to its core, so the diffuse floor is fitted
      // with the amplitude: the separation's estimate is biased by the tail it cannot see
      // (plastic on a goniometer layout: rho_d 0.4511 for 0.45, which shifted nu and b
      // and put 3 % on a held-out incidence; fitted jointly, 0.4500).
      const AmplitudeDiffuseFit fit =
          fit_amplitude_and_diffuse(amplitude_accumulators[c], bounded, std::max(1.0, 2.0 * params.rho_d[c]));
      free_fits[c] = fit;
      params.rho_d[c] = fit.rho_d;
      params.fresnel_r0[c] = fit.amplitude.normal;
      params.fresnel_rise[c] = fit.amplitude.rise;
    } else {
      AmplitudeAccumulator& acc = amplitude_accumulators[c];
      acc.set_rho_d(params.rho_d[c]);
      const AmplitudeFit fit = fit_amplitude(acc, bounded);
      params.fresnel_r0[c] = fit.normal;
      params.fresnel_rise[c] = fit.rise;
    }
  }
  model.amplitude = AmplitudeDecision{};
  model.amplitude.rise_exponent = rise_exponent;
  model.amplitude.rise = rise_exponent_choice(opt, rise_exponent, closed_form, model.linear_rise_tried);
  if (!schlick && closed_form) {
    tie_rise(state, amplitude_accumulators, free_fits, rise_exponent);
  } else {
    model.amplitude.kind = schlick ? AmplitudeDecision::Kind::schlick_grid : AmplitudeDecision::Kind::free_per_channel;
  }
  return lobe_values;
}

}  // namespace brdfmap
