#include "fit/mixture_shape.h"

#include <algorithm>

namespace brdfmap {

DensityParameters density_on_grid(const EmState& em_state, const DistributionGrid& grid) {
  DensityParameters p;
  p.form = grid.form;
  p.rho_s = em_state.rho_s;
  p.u = {em_state.u.weights, em_state.u.offset, em_state.u.spacing, em_state.u.period};
  p.v = {em_state.v.weights, em_state.v.offset, em_state.v.spacing, em_state.v.period};
  p.phi0 = grid.form == DensityForm::separable ? 0.0 : grid.phi0;
  if (grid.form == DensityForm::elliptical) {
    p.alpha_x = grid.alpha_x;
    p.alpha_y = grid.alpha_y;
  }
  return p;
}

std::optional<std::string> MixtureShape::fit_lobe(FitState& state, int l, int outer, int max_outer,
                                                  const std::vector<ObservedDistribution>& distributions,
                                                  bool& any_signal) {
  const FitOptions& opt = state.opt;
  const DistributionGrid& grid = state.grid;
  FitCandidate& model = state.model;
  EmSettings& settings = state.settings;
  const ObservedDistribution& d = distributions[l];
  if (!(d.mass().sum() > 0.0)) {
    // No positive specular residual for this lobe: a purely diffuse channel.
    model.params.lobes.resize(state.lobe_count);
    DensityParameters zero =
        density_on_grid(initial_em_state(grid, Eigen::MatrixXd::Ones(grid.a_count(), grid.b_count()),
                                         opt.m_components, state.elliptical ? 1 : opt.n_components),
                        grid);
    zero.rho_s = 0.0;
    model.params.lobes[l] = zero;
    return std::nullopt;
  }
  any_signal = true;
  // Half the finest cell: a narrower component is below what d can resolve.
  settings.min_a_spacing = 0.5 * *std::min_element(grid.a_widths.begin(), grid.a_widths.end());
  settings.min_b_spacing = 0.5 * *std::min_element(grid.b_widths.begin(), grid.b_widths.end());
  // Elliptical: the b axis is one periodic cell and v one component as wide as the
  // period, i.e. flat (its wrapped Gaussian varies by ~1e-9 over the cell).
  if (state.elliptical) settings.min_b_spacing = grid.b_period;
  const int n_count = state.elliptical ? 1 : opt.n_components;
  EmState& em_state = model.states[l];
  if (outer == 1 && !warm_) {
    em_state = best_initial_em_state(d, opt.m_components, n_count, settings);
    em_state.u.spacing = std::max(em_state.u.spacing, settings.min_a_spacing);
    em_state.v.spacing = std::max(em_state.v.spacing, settings.min_b_spacing);
  }
  const EmReport em = run_em(d, em_state, settings, [&](int inner, double objective) {
    state.report("em", outer, inner, objective,
                 (outer - 1.0 + static_cast<double>(inner) / opt.max_inner_iterations) / max_outer);
    return true;
  });
  state.diag.inner_iterations += em.iterations;
  state.diag.objective_trace.insert(state.diag.objective_trace.end(), em.objective_trace.begin(),
                                    em.objective_trace.end());
  if (em.failed) return em.reason + " (outer iteration " + std::to_string(outer) + ")";
  model.params.lobes.resize(state.lobe_count);
  model.params.lobes[l] = density_on_grid(em_state, grid);
  return std::nullopt;
}

}  // namespace brdfmap
