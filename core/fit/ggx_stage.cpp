#include "fit/ggx_stage.h"

#include <algorithm>

#include "fit/candidate_selection.h"
#include "fit/noise_refit_stage.h"

namespace brdfmap {

namespace {

// The GGX candidate is not refined on all samples when its error on the refinement's subset is
// more than this fraction above the free tail's error (the noisy Ward satin: 22x on the
// subset, 7x on all samples): the decision is clear there.
constexpr double kGgxScreen = 0.5;
// A weighted squared error over the weighted sum of values^2 below this is rounding: a relative
// RMS of 4 machine epsilons (an exact GGX through the model's formula is 2e-16 to 4e-16 off
// the same GGX written as D G1 G1 F / (4 cos cos)).
constexpr double kRoundingError = 16.0 * 4.93e-32;

/// Why GGX is not tried for the candidate, or nothing when it is.
std::optional<TailDecision::Kind> ggx_not_tried(const FitState& state) {
  using Kind = TailDecision::Kind;
  const FitParameters& params = state.model.params;
  if (state.opt.tail_index == TailIndex::free) return Kind::requested_free;
  if (state.lobe_count != 1) return Kind::per_channel_lobes;
  if (state.schlick) return Kind::schlick_grid;
  if (params.lobes.size() != 1 || !(params.lobes[0].rho_s > 0.0) || params.lobes[0].profile != ProfileShape::student_t) {
    return Kind::no_lobe;
  }
  if (params.fresnel_exponent != kSchlickRiseExponent) return Kind::linear_rise;
  return std::nullopt;
}

GgxTie tie_of(const GgxRefinementSettings& settings, const GgxRefinement& refined) {
  GgxTie tie;
  if (settings.tie == RiseTie::per_channel) {
    tie.kind = GgxTie::Kind::per_channel;
  } else if (settings.refine_ratio) {
    tie.kind = GgxTie::Kind::shared;
    tie.ratio = refined.ratio;
  }
  return tie;
}

}  // namespace

FitParameters with_ggx_lobe(const FitParameters& base, const GgxRefinement& refined, bool isotropic) {
  FitParameters model = base;
  DensityParameters& g = model.lobes[0];
  g.profile_beta = 1.0;
  g.profile_nu = 1.0;
  g.alpha_x = refined.alpha_x;
  g.alpha_y = refined.alpha_y;
  g.phi0 = isotropic ? base.lobes[0].phi0 : refined.phi0;
  model.rho_d = refined.rho_d;
  model.fresnel_r0 = refined.normal;
  model.fresnel_rise = refined.rise;
  return model;
}

void refine_as_ggx(FitState& state) {
  FitDiagnostics& diag = state.diag;
  TailDecision& decision = state.model.tail;
  decision = TailDecision{};
  if (auto kind = ggx_not_tried(state)) {
    decision.kind = *kind;
    return;
  }
  const FitOptions& opt = state.opt;
  FitCandidate& model = state.model;
  const FitClock::time_point t0 = FitClock::now();
  state.report("ggx_refinement", model.outer_iterations, 0, kNoObjective, 1.0);
  const FitParameters base = model.params;
  const DensityParameters& lobe = base.lobes[0];
  // The simplest amplitude first, Schlick's rise (b_c = 1 - a_c); the tie the closed form
  // chose (a shared r, or a free rise per channel) only replaces it when it lowers the
  // error by more than kSharedRiseTolerance, as in the closed form's own choice. That
  // choice was made with the Student-t's shape, whose small misfit a freer rise absorbs (a
  // GGX plastic: r = 1.00001); refined as GGX the shape is exact and Schlick's rise is again
  // the simplest that fits.
  GgxRefinementSettings gs;
  gs.isotropic = diag.isotropic;
  gs.rise_exponent = base.fresnel_exponent;
  gs.tie = RiseTie::ratio;
  gs.refine_ratio = false;
  gs.bounded = opt.amplitude == AmplitudeMode::bounded;
  for (int c = 0; c < 3; ++c) gs.rho_d_max[c] = std::max(1.0, 2.0 * base.rho_d[c]);
  const double free_error = state.weighted_error(base);
  if (opt.tail_index != TailIndex::ggx) gs.screen_error = (1.0 + kGgxScreen) * free_error;
  GgxRefinementStart from;
  from.alpha_x = ggx_alpha_from_student_t(lobe.alpha_x, lobe.profile_beta, lobe.profile_nu);
  from.alpha_y = ggx_alpha_from_student_t(lobe.alpha_y, lobe.profile_beta, lobe.profile_nu);
  from.phi0 = lobe.phi0;
  from.ratio = 1.0;
  GgxRefinement ggx = refine_ggx(state.samples, from, gs, {}, &state.directions);
  GgxRefinementSettings kept_settings = gs;
  // Nothing beats an error at rounding, and a screened-out GGX stays out.
  if ((model.amplitude_tie != RiseTie::ratio || model.amplitude_ratio_free) && !ggx.screened_out &&
      !(ggx.valid && ggx.error <= kRoundingError)) {
    GgxRefinementSettings richer = gs;
    richer.tie = model.amplitude_tie;
    richer.refine_ratio = model.amplitude_ratio_free;
    GgxRefinementStart near = from;
    if (ggx.valid) {
      near.alpha_x = ggx.alpha_x;
      near.alpha_y = ggx.alpha_y;
      near.phi0 = ggx.phi0;
    }
    const GgxRefinement rich = refine_ggx(state.samples, near, richer, {}, &state.directions);
    // Errors below kRoundingError are the arithmetic's, not the fit's: they compare equal.
    if (rich.valid && (!ggx.valid || !keeps_preferred(std::max(ggx.error, kRoundingError),
                                                      std::max(rich.error, kRoundingError), kSharedRiseTolerance))) {
      ggx = rich;
      kept_settings = richer;
    }
  }
  decision.ggx_error = ggx.error;
  decision.free_error = free_error;
  decision.free_nu = lobe.profile_nu;
  decision.screen_factor = 1.0 + kGgxScreen;
  decision.ggx_requested = opt.tail_index == TailIndex::ggx;
  decision.tie = tie_of(kept_settings, ggx);
  if (ggx.screened_out) {
    decision.kind = TailDecision::Kind::screened_out;
  } else if (!ggx.valid) {
    decision.kind = TailDecision::Kind::no_admissible;
  } else {
    decision.kind = TailDecision::Kind::compared;
    // The refinement's error is this measure of the GGX model (its residuals are the
    // fitted BRDF's at the samples).
    decision.ggx_kept = decision.ggx_requested || keeps_preferred(ggx.error, free_error, kGgxTolerance);
    if (decision.ggx_kept) {
      model.params = with_ggx_lobe(base, ggx, gs.isotropic);
      model.amplitude.ggx = decision.tie;
      // The result is the refinement's, so is its convergence: the outer loop's last change
      // describes the Student-t model it replaced.
      if (!model.converged) decision.replaced_capped_change = model.last_change;
      model.ggx_taken = true;
      model.last_change = ggx.last_change;
      model.converged = ggx.last_change < opt.tolerance;
      // Noisy samples: refit with each sample's weight divided by its noise variance.
      if (opt.noise_weighting != NoiseWeighting::off && !(ggx.error <= kRoundingError)) {
        decision.noise = refit_with_noise_weights(state, base, ggx, kept_settings);
      }
    }
  }
  diag.timings_seconds["ggx"] = seconds_since(t0);
}

}  // namespace brdfmap
