#include "fit/closed_form_shape.h"

#include <cmath>


namespace brdfmap {

namespace {

// After its first search the axes' ratio (log) is refined within this distance of its last value.
constexpr double kRatioRefinementStep = 0.04;
// Later refinements of the axes' angle search within this many radians of the last value.
constexpr double kAngleRefinementStep = 0.003;
// An angle refinement that moved the axes by less than this (radians) ends their refinement.
constexpr double kAngleSettled = 2e-5;
/// The share of F at normal incidence that F must lose towards grazing (b_c < -share a_c) before
/// auto tries the linear rise: a Ward-like lobe fitted with n = 5 sits at b = -a; a metal's red
/// channel (a near 1, b near 0) can dip a little below 0 in an early iteration, and a search
/// more for it costs ~15 % of the fit (brushed copper, paired runs: 0.215 -> 0.257 s) and keeps n = 5.
constexpr double kDimmingShare = 0.25;

/// The closed form's settings for lobe l of the candidate.
ClosedFormSettings closed_form_settings(const FitState& state, int l) {
  const FitOptions& opt = state.opt;
  const FitCandidate& model = state.model;
  const FitParameters& params = model.params;
  const int lobe_count = state.lobe_count;
  ClosedFormSettings cs;
  cs.phi0 = state.grid.phi0;
  cs.alpha_x = state.grid.alpha_x;
  cs.alpha_y = state.grid.alpha_y;
  cs.bounded = opt.amplitude == AmplitudeMode::bounded;
  // The rise exponent: one per model, so a lobe per channel keeps Schlick's unless the
  // linear one is requested (three lobes could choose differently). Under auto the
  // linear rise is tried once the amplitude dims towards grazing (some channel's F falls
  // by more than kDimmingShare from normal incidence to grazing: a lobe no Fresnel rise
  // describes) or was chosen before; a lobe that rises towards grazing (metals,
  // dielectrics) pays for one search only.
  cs.rise_exponents = {opt.rise_exponent == RiseExponent::linear ? kLinearRiseExponent : kSchlickRiseExponent};
  if (opt.rise_exponent == RiseExponent::automatic && !state.schlick && lobe_count == 1) {
    bool dims = false;
    for (int c = 0; c < 3; ++c) dims = dims || params.fresnel_rise[c] < -kDimmingShare * params.fresnel_r0[c];
    if (dims || params.fresnel_exponent == kLinearRiseExponent) cs.rise_exponents.push_back(kLinearRiseExponent);
  }
  if (lobe_count == 3) cs.channels = {l};
  for (int c = 0; c < 3; ++c) cs.rho_d_max[c] = std::max(1.0, 2.0 * params.rho_d[c]);
  const bool first = model.closed_fits.size() != static_cast<std::size_t>(lobe_count);
  // The axes' ratio is refined on every iteration whose g comes from a fitted density
  // (never for an isotropic fit: it would break the rotation invariance): over the
  // whole range the first time, then within kRatioRefinementStep of the last value.
  cs.refine_ratio = !state.diag.isotropic && model.lobes[l].lobe.has_value();
  if (cs.refine_ratio && model.ratio_refined) cs.ratio_bracket = kRatioRefinementStep;
  // The axes' angle with the ratio (never for an isotropic fit).
  // Once an iteration moved it by less than kAngleSettled the angle is kept.
  cs.refine_angle =
      cs.refine_ratio && !(l < static_cast<int>(model.angle_settled.size()) && model.angle_settled[l]);
  if (cs.refine_angle && model.ratio_refined) cs.angle_bracket = kAngleRefinementStep;
  if (!first) {
    const ClosedFormFit& previous = model.closed_fits[l];
    cs.start_valid = true;
    cs.start_beta = previous.beta;
    cs.start_nu = previous.nu;
    cs.start_kappa = previous.kappa;
    cs.start_angle = previous.angle;
    cs.start_rise_exponent = previous.rise_exponent;
  }
  return cs;
}

}  // namespace

std::optional<std::string> ClosedFormShape::fit_lobe(FitState& state, int l, int outer, int max_outer,
                                                     const std::vector<ObservedDistribution>&,
                                                     bool& any_signal) {
  FitCandidate& model = state.model;
  const int lobe_count = state.lobe_count;
  const DistributionGrid& grid = state.grid;
  state.report("closed_form", outer, 0,
               model.closed_fits.size() == static_cast<std::size_t>(lobe_count) ? model.closed_fits[l].error
                                                                                : kNoObjective,
               (outer - 1.0 + (l + 0.5) / lobe_count) / max_outer);
  const ClosedFormSettings cs = closed_form_settings(state, l);
  if (cs.rise_exponents.size() > 1) model.linear_rise_tried = true;
  points_.clear();
  points_.reserve(state.samples.size());
  const std::vector<double> inverse = model.lobes[l].inverse_factors(state.samples, state.directions);
  for (std::size_t i = 0; i < state.samples.size(); ++i) {
    const PreparedSample& s = state.samples[i];
    const double cos2 = s.h.z * s.h.z;
    const double scale = 1.0 / (inverse[i] * cos2 * cos2);
    if (!std::isfinite(scale) || !(scale > 0.0)) continue;
    points_.push_back({s.h, s.weight, scale, s.cos_d, s.value});
  }
  // The fit's groups of half vectors are those of state.samples: only when no sample was left
  // out are they the points'.
  const DirectionGroups& groups = state.directions.h_folded;
  const bool every_sample = points_.size() == state.samples.size() && groups.group.size() == points_.size();
  const ClosedFormFit fitted = fit_closed_form(points_, cs, every_sample ? &groups : nullptr);
  if (cs.refine_ratio && l == lobe_count - 1) model.ratio_refined = true;
  model.angle_settled.resize(lobe_count, false);
  if (cs.refine_angle && std::fabs(fitted.angle - cs.start_angle) < kAngleSettled) model.angle_settled[l] = true;
  if (!fitted.valid) return std::string("the closed-form profile could not be fitted");
  model.closed_fits.resize(lobe_count);
  model.closed_fits[l] = fitted;
  model.params.fresnel_exponent = fitted.rise_exponent;
  DensityParameters closed = density_on_grid(
      initial_em_state(grid, Eigen::MatrixXd::Ones(grid.a_count(), grid.b_count()), 1, 1), grid);
  closed.profile = ProfileShape::student_t;
  closed.profile_beta = fitted.beta;
  closed.profile_nu = fitted.nu;
  closed.alpha_x = grid.alpha_x * std::exp(0.5 * fitted.kappa);
  closed.alpha_y = grid.alpha_y * std::exp(-0.5 * fitted.kappa);
  closed.phi0 = grid.phi0 + fitted.angle;
  closed.rho_s = 1.0;
  model.params.lobes.resize(lobe_count);
  model.params.lobes[l] = closed;
  any_signal = true;
  return std::nullopt;
}

}  // namespace brdfmap
