// MAP-EM for the product of two constrained Gaussian mixtures on a tensor grid.
#include "fit/em_fitter.h"

#include <algorithm>
#include <cmath>

namespace brdfmap {

namespace {

// Smallest spacing tau / sigma the M-step keeps. Far below any grid cell; it only stops a
// degenerate data set (all mass in one cell) from driving the spacing to zero and f to Inf.
constexpr double kMinSpacing = 1e-6;
// Floor of the grid density in the E-step. A cell with data but (numerically) zero density is
// beyond every component's reach; the floor keeps D / f finite, and that cell then contributes
// nothing to the statistics.
constexpr double kMinDensity = 1e-300;
// Floor of a mixture weight when its logarithm is taken by the objective.
constexpr double kMinWeight = 1e-300;

struct Designs {
  Eigen::MatrixXd a0, a1, a2, b0, b1, b2;
};

Designs designs(const DistributionGrid& grid, const EmState& state) {
  Designs d;
  state.u.design(grid.a_nodes, d.a0, &d.a1, &d.a2);
  state.v.design(grid.b_nodes, d.b0, &d.b1, &d.b2);
  return d;
}

Eigen::VectorXd weights_of(const ConstrainedGmm& g) {
  return Eigen::Map<const Eigen::VectorXd>(g.weights.data(), g.size());
}

Eigen::VectorXd index_vector(int count) {
  Eigen::VectorXd k(count);
  for (int i = 0; i < count; ++i) k(i) = i + 1.0;
  return k;
}

/// Solves W s^2 + mu s - nu = 0 for its positive root without cancellation.
double spacing_root(double w, double mu, double nu) {
  nu = std::max(nu, 0.0);  // rounding can make a sum of squares a hair negative
  const double disc = std::sqrt(mu * mu + 4.0 * w * nu);
  if (mu > 0.0) return (disc + mu) > 0.0 ? 2.0 * nu / (disc + mu) : 0.0;
  return (disc - mu) / (2.0 * w);
}

double normal_quantile_position(const std::vector<double>& nodes, const Eigen::VectorXd& marginal,
                                double fraction) {
  const double total = marginal.sum();
  double acc = 0.0;
  for (int i = 0; i < marginal.size(); ++i) {
    acc += marginal(i);
    if (acc >= fraction * total) return nodes[i];
  }
  return nodes.back();
}

ConstrainedGmm initial_axis(const std::vector<double>& nodes, const std::vector<double>& widths,
                            const Eigen::VectorXd& marginal, int count, double period,
                            double tail_fraction) {
  ConstrainedGmm g;
  g.period = period;
  if (period > 0.0) {
    g.spacing = period / count;
    g.offset = -0.5 * g.spacing;
  } else {
    const double lo = normal_quantile_position(nodes, marginal, tail_fraction);
    const double hi = normal_quantile_position(nodes, marginal, 1.0 - tail_fraction);
    double min_width = widths[0];
    for (double w : widths) min_width = std::min(min_width, w);
    g.spacing = std::max(count > 1 ? (hi - lo) / (count - 1) : 0.5 * (hi - lo), min_width);
    g.offset = (count > 1 ? lo : 0.5 * (lo + hi)) - g.spacing;
  }
  // Weight of component k: the marginal density at its mean (nearest node), plus a floor of
  // 1% of the mean weight so every component starts alive and EM can move mass to it.
  g.weights.assign(count, 0.0);
  for (int k = 1; k <= count; ++k) {
    double x = g.mean(k);
    if (period > 0.0) x = wrap_angle(x, period);
    std::size_t best = 0;
    for (std::size_t i = 1; i < nodes.size(); ++i) {
      if (std::fabs(nodes[i] - x) < std::fabs(nodes[best] - x)) best = i;
    }
    g.weights[k - 1] = marginal(static_cast<int>(best)) / widths[best];
  }
  double sum = 0.0;
  for (double w : g.weights) sum += w;
  const double floor = sum > 0.0 ? 0.01 * sum / count : 1.0;
  sum = 0.0;
  for (double& w : g.weights) {
    w += floor;
    sum += w;
  }
  for (double& w : g.weights) w /= sum;
  return g;
}

}  // namespace

EmState initial_em_state(const DistributionGrid& grid, const Eigen::MatrixXd& mass, int m_count,
                         int n_count, double tail_fraction) {
  EmState state;
  const Eigen::VectorXd marginal_a = mass.rowwise().sum();
  const Eigen::VectorXd marginal_b = mass.colwise().sum().transpose();
  state.u = initial_axis(grid.a_nodes, grid.a_widths, marginal_a, m_count, 0.0, tail_fraction);
  state.v = initial_axis(grid.b_nodes, grid.b_widths, marginal_b, n_count, grid.b_period,
                         tail_fraction);
  state.rho_s = mass.sum();
  return state;
}

Eigen::MatrixXd mixture_on_grid(const DistributionGrid& grid, const EmState& state) {
  Eigen::MatrixXd a0, b0;
  state.u.design(grid.a_nodes, a0);
  state.v.design(grid.b_nodes, b0);
  const Eigen::VectorXd au = a0 * weights_of(state.u);
  const Eigen::VectorXd bv = b0 * weights_of(state.v);
  return au * bv.transpose();
}

double map_objective(const DistributionGrid& grid, const Eigen::MatrixXd& mass,
                     const EmState& state, double prior_weight) {
  const Eigen::MatrixXd f = mixture_on_grid(grid, state);
  double value = 0.0;
  for (int j = 0; j < mass.cols(); ++j) {
    for (int i = 0; i < mass.rows(); ++i) {
      if (mass(i, j) > 0.0) value += mass(i, j) * std::log(std::max(f(i, j), kMinDensity));
    }
  }
  if (prior_weight > 0.0) {
    const double alpha = 1.0 / state.u.size();
    for (double w : state.u.weights) value += prior_weight * alpha * std::log(std::max(w, kMinWeight));
  }
  return value;
}

EmStatistics e_step(const DistributionGrid& grid, const Eigen::MatrixXd& mass, const EmState& state) {
  const Designs d = designs(grid, state);
  const Eigen::VectorXd u = weights_of(state.u);
  const Eigen::VectorXd v = weights_of(state.v);
  const Eigen::VectorXd au = d.a0 * u;
  const Eigen::VectorXd bv = d.b0 * v;
  // R = D / f with f = au bv^T, formed cell by cell (O(G)).
  Eigen::MatrixXd ratio(mass.rows(), mass.cols());
  EmStatistics s;
  for (int j = 0; j < mass.cols(); ++j) {
    for (int i = 0; i < mass.rows(); ++i) {
      const double f = std::max(au(i) * bv(j), kMinDensity);
      const double m = mass(i, j);
      ratio(i, j) = m > 0.0 ? m / f : 0.0;
      if (m > 0.0) s.log_likelihood += m * std::log(f);
    }
  }
  const Eigen::VectorXd ra = ratio * bv;              // sum_b R(a, b) (B v)(b)
  const Eigen::VectorXd rb = ratio.transpose() * au;  // sum_a R(a, b) (A u)(a)
  s.s_a = u.cwiseProduct(d.a0.transpose() * ra);
  s.first_a = u.cwiseProduct(d.a1.transpose() * ra);
  s.second_a = u.cwiseProduct(d.a2.transpose() * ra);
  s.s_b = v.cwiseProduct(d.b0.transpose() * rb);
  s.first_b = v.cwiseProduct(d.b1.transpose() * rb);
  s.second_b = v.cwiseProduct(d.b2.transpose() * rb);
  // Cross terms of the printed update: sum lambda D n a' = P^T R Q with
  // P(a) = sum_m u_m A1(a, m), Q(b) = sum_n n v_n B0(b, n); and symmetrically for b.
  const Eigen::VectorXd index_m = index_vector(state.u.size());
  const Eigen::VectorXd index_n = index_vector(state.v.size());
  const Eigen::VectorXd p_first = d.a1 * u;
  const Eigen::VectorXd q_index = d.b0 * index_n.cwiseProduct(v);
  s.cross_a = p_first.dot(ratio * q_index);
  const Eigen::VectorXd p_index = d.a0 * index_m.cwiseProduct(u);
  const Eigen::VectorXd q_first = d.b1 * v;
  s.cross_b = p_index.dot(ratio * q_first);
  return s;
}

EmStatistics e_step_direct(const DistributionGrid& grid, const Eigen::MatrixXd& mass,
                           const EmState& state) {
  const Designs d = designs(grid, state);
  const int m_count = state.u.size();
  const int n_count = state.v.size();
  EmStatistics s;
  s.s_a = s.first_a = s.second_a = Eigen::VectorXd::Zero(m_count);
  s.s_b = s.first_b = s.second_b = Eigen::VectorXd::Zero(n_count);
  std::vector<double> fa(m_count), fb(n_count);
  for (int i = 0; i < mass.rows(); ++i) {
    for (int j = 0; j < mass.cols(); ++j) {
      const double m = mass(i, j);
      if (!(m > 0.0)) continue;
      double f = 0.0;
      for (int a = 0; a < m_count; ++a) fa[a] = state.u.weights[a] * d.a0(i, a);
      for (int b = 0; b < n_count; ++b) fb[b] = state.v.weights[b] * d.b0(j, b);
      for (int a = 0; a < m_count; ++a) {
        for (int b = 0; b < n_count; ++b) f += fa[a] * fb[b];
      }
      f = std::max(f, kMinDensity);
      s.log_likelihood += m * std::log(f);
      for (int a = 0; a < m_count; ++a) {
        // Conditional moments of the unwrapped coordinate given component a (A1/A0, A2/A0).
        const double mean_a = d.a0(i, a) > 0.0 ? d.a1(i, a) / d.a0(i, a) : 0.0;
        const double square_a = d.a0(i, a) > 0.0 ? d.a2(i, a) / d.a0(i, a) : 0.0;
        for (int b = 0; b < n_count; ++b) {
          const double lambda_mass = m * fa[a] * fb[b] / f;
          if (lambda_mass == 0.0) continue;
          const double mean_b = d.b1(j, b) / d.b0(j, b);
          const double square_b = d.b2(j, b) / d.b0(j, b);
          s.s_a(a) += lambda_mass;
          s.first_a(a) += lambda_mass * mean_a;
          s.second_a(a) += lambda_mass * square_a;
          s.s_b(b) += lambda_mass;
          s.first_b(b) += lambda_mass * mean_b;
          s.second_b(b) += lambda_mass * square_b;
          s.cross_a += lambda_mass * (b + 1) * mean_a;
          s.cross_b += lambda_mass * (a + 1) * mean_b;
        }
      }
    }
  }
  return s;
}

EmState m_step(const EmStatistics& s, const EmState& previous, double prior_weight,
               bool printed_appendix_update, double min_a_spacing, double min_b_spacing) {
  EmState next = previous;
  const int m_count = previous.u.size();
  const int n_count = previous.v.size();
  const Eigen::VectorXd index_m = index_vector(m_count);
  const Eigen::VectorXd index_n = index_vector(n_count);
  const double w = s.s_a.sum();
  next.rho_s = w;
  if (!(w > 0.0) || !std::isfinite(w)) return next;  // nothing to fit; the caller reports it
  // u (Dirichlet prior, eq. 19) and v.
  const double alpha = 1.0 / m_count;
  for (int m = 0; m < m_count; ++m) {
    next.u.weights[m] = (prior_weight * alpha + s.s_a(m)) / (prior_weight + w);
  }
  for (int n = 0; n < n_count; ++n) next.v.weights[n] = s.s_b(n) / w;
  // Gamma with the current tau, then tau with the new Gamma (ECM).
  const double tau = previous.u.spacing;
  const double gamma = (s.first_a.sum() - tau * index_m.dot(s.s_a)) / w;
  double mu = 0.0;
  if (printed_appendix_update) {
    mu = s.cross_a - gamma * index_n.dot(s.s_b);  // the paper's typo: n in mu
  } else {
    mu = index_m.dot(s.first_a - gamma * s.s_a);
  }
  const double nu = s.second_a.sum() - 2.0 * gamma * s.first_a.sum() + gamma * gamma * w;
  next.u.offset = gamma;
  next.u.spacing = std::max({spacing_root(w, mu, nu), kMinSpacing, min_a_spacing});
  // Lambda with the current sigma, then sigma with the new Lambda.
  const double sigma = previous.v.spacing;
  double lambda_offset = (s.first_b.sum() - sigma * index_n.dot(s.s_b)) / w;
  double xi = 0.0;
  if (printed_appendix_update) {
    xi = s.cross_b - lambda_offset * index_m.dot(s.s_a);  // the paper's typo: m in xi
  } else {
    xi = index_n.dot(s.first_b - lambda_offset * s.s_b);
  }
  const double eta = s.second_b.sum() - 2.0 * lambda_offset * s.first_b.sum() +
                     lambda_offset * lambda_offset * w;
  double new_sigma = std::max({spacing_root(w, xi, eta), kMinSpacing, min_b_spacing});
  if (previous.v.period > 0.0) {
    // Wider than the period, a wrapped component is flat: nothing is gained, so stop there.
    new_sigma = std::min(new_sigma, previous.v.period);
    // Shifting Lambda by whole periods leaves the wrapped mixture unchanged; keep it small.
    lambda_offset -= previous.v.period * std::round(lambda_offset / previous.v.period);
  }
  next.v.offset = lambda_offset;
  next.v.spacing = new_sigma;
  return next;
}

EmState em_iteration(const DistributionGrid& grid, const Eigen::MatrixXd& mass,
                     const EmState& state, double prior_weight, bool printed_appendix_update) {
  return m_step(e_step(grid, mass, state), state, prior_weight, printed_appendix_update);
}

EmState em_iteration_direct(const DistributionGrid& grid, const Eigen::MatrixXd& mass,
                            const EmState& state, double prior_weight,
                            bool printed_appendix_update) {
  return m_step(e_step_direct(grid, mass, state), state, prior_weight, printed_appendix_update);
}

namespace {

bool state_is_finite(const EmState& s) {
  if (!std::isfinite(s.u.offset) || !std::isfinite(s.u.spacing) || !std::isfinite(s.v.offset) ||
      !std::isfinite(s.v.spacing) || !std::isfinite(s.rho_s)) {
    return false;
  }
  for (double w : s.u.weights) if (!std::isfinite(w)) return false;
  for (double w : s.v.weights) if (!std::isfinite(w)) return false;
  return true;
}

/// Observed-mass fraction P_obs of the model and, when `imputed` is given, the complete masses.
double impute(const Eigen::MatrixXd& observed_mass, const Eigen::MatrixXd& observed,
              const Eigen::MatrixXd& areas, const Eigen::MatrixXd& f, Eigen::MatrixXd* imputed) {
  const Eigen::MatrixXd cell_probability = f.cwiseProduct(areas);
  const double p_obs = cell_probability.cwiseProduct(observed).sum();
  if (imputed) {
    // Expected mass of every unobserved cell given unit observed mass: P_cell / P_obs.
    const double scale = p_obs > 0.0 ? 1.0 / p_obs : 0.0;
    const Eigen::MatrixXd unobserved = Eigen::MatrixXd::Ones(f.rows(), f.cols()) - observed;
    *imputed = observed_mass + scale * cell_probability.cwiseProduct(unobserved);
  }
  return p_obs;
}

}  // namespace

EmReport run_em(const ObservedDistribution& d, EmState& state, const EmSettings& settings,
                const EmIterationCallback& on_iteration) {
  EmReport report;
  const Eigen::MatrixXd raw_mass = d.mass();
  const double total = raw_mass.sum();
  if (!(total > 0.0) || !std::isfinite(total)) {
    report.failed = true;
    report.reason = "the observed distribution has no positive mass (no specular signal)";
    return report;
  }
  const Eigen::MatrixXd observed_mass = raw_mass / total;
  const Eigen::MatrixXd areas = d.areas();
  const DistributionGrid& grid = d.grid;
  double previous = 0.0;
  Eigen::MatrixXd mass = observed_mass;
  for (int it = 1; it <= settings.max_iterations; ++it) {
    if (settings.impute_missing) impute(observed_mass, d.observed, areas, mixture_on_grid(grid, state), &mass);
    const EmStatistics stats = settings.direct_reference ? e_step_direct(grid, mass, state)
                                                         : e_step(grid, mass, state);
    EmState next = m_step(stats, state, settings.prior_weight, settings.printed_appendix_update,
                          settings.min_a_spacing, settings.min_b_spacing);
    if (!state_is_finite(next) || !(next.rho_s > 0.0)) {
      report.failed = true;
      report.reason = "EM produced non-finite parameters at inner iteration " + std::to_string(it);
      return report;
    }
    double objective = 0.0;
    if (settings.impute_missing) {
      const Eigen::MatrixXd f = mixture_on_grid(grid, next);
      const double p_obs = impute(observed_mass, d.observed, areas, f, nullptr);
      objective = map_objective(grid, observed_mass, next, settings.prior_weight) -
                  std::log(std::max(p_obs, kMinDensity));
    } else {
      objective = map_objective(grid, observed_mass, next, settings.prior_weight);
    }
    if (!std::isfinite(objective)) {
      report.failed = true;
      report.reason = "EM objective became non-finite at inner iteration " + std::to_string(it);
      return report;
    }
    // With imputation the M-step maximises the completed-data objective of continuous
    // Gaussians, not exactly the truncated grid likelihood, so near convergence a step can lower
    // the latter by a hair (also rounding with fixed d). Such a step is not taken: the run stops
    // at the best state, and the reported objective never falls.
    if (it > 1 && objective < previous) {
      report.converged = true;
      break;
    }
    state = next;
    report.objective_trace.push_back(objective);
    report.iterations = it;
    if (on_iteration && !on_iteration(it, objective)) {
      report.reason = "cancelled";
      return report;
    }
    if (it > 1 && std::fabs(objective - previous) <= settings.tolerance * std::max(1.0, std::fabs(objective))) {
      report.converged = true;
      break;
    }
    previous = objective;
  }
  // rho_s in the units of d: d ~ rho_s f on the observed cells, so rho_s = D_obs / P_obs
  // (the Poisson estimate of the scale; P_obs > 0 whenever the fit did not fail).
  const double p_obs = impute(observed_mass, d.observed, areas, mixture_on_grid(grid, state), nullptr);
  state.rho_s = p_obs > 0.0 ? total / p_obs : total;
  return report;
}

EmState best_initial_em_state(const ObservedDistribution& d, int m_count, int n_count,
                              const EmSettings& settings) {
  const Eigen::MatrixXd mass = d.mass();
  EmSettings trial = settings;
  trial.max_iterations = std::min(settings.max_iterations, 15);
  EmState best;
  double best_objective = -INFINITY;
  bool found = false;
  for (double tail : {0.005, 0.025, 0.1, 0.2}) {
    EmState state = initial_em_state(d.grid, mass, m_count, n_count, tail);
    const EmReport report = run_em(d, state, trial);
    if (report.failed || report.objective_trace.empty()) continue;
    if (!found || report.objective_trace.back() > best_objective) {
      best = state;
      best_objective = report.objective_trace.back();
      found = true;
    }
  }
  return found ? best : initial_em_state(d.grid, mass, m_count, n_count);
}

}  // namespace brdfmap
