// The inner MAP-EM of the reconstruction (docs/method.md section 2, eq. 13-21): fits the product of
// two constrained Gaussian mixtures u (axis a: theta or x) and v (axis b: phi or y) to the
// cell masses D of an observed distribution, maximising
//
//   L(Theta) = sum_cells D log f(a, b) + prior_weight * sum_m alpha_m log u_m     (eq. 20)
//
// with f = (A u)(B v)^T the mixture density on the grid, A[a][m] = N_m(a), B[b][n] = N_n(b),
// alpha_m = 1 / M (Dirichlet prior on u, eq. 19). The E-step responsibilities
// lambda_mn = u_m v_n N_m N_n / f are never formed: every statistic the M-step needs is a
// matrix product such as A^T ((D / f) B v), O(G + G_a M + G_b N) per iteration for G cells.
// em_iteration_direct() forms lambda explicitly, O(G M N): the reference the tests compare to.
//
// M-step (closed form, an ECM sequence so each step raises L for fixed D): rho_s = W,
// u_m = (w alpha_m + S_m) / (w + W), v_n = S_n / W, Gamma with the current tau, then
// tau = (sqrt(mu^2 + 4 W nu) - mu) / (2 W) with mu = sum lambda D m (a - Gamma) -- the index
// m of the a-component: the CORRECTED update (docs/method.md erratum); likewise Lambda, sigma with n.
// `printed_appendix_update` reproduces the paper's typo (n in mu, m in xi) for tests.
//
// Missing cells: with `impute_missing` (EM for incomplete data) every unobserved cell receives
// the mass the current model predicts for it before each E-step, so holes carry no false zeros
// and the objective is the truncated likelihood sum_obs D log(f / P_obs).
#pragma once

#include <functional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "fit/observed_distribution.h"
#include "math/constrained_gmm.h"

namespace brdfmap {

/// Parameters the inner EM updates.
struct EmState {
  ConstrainedGmm u;    ///< along the a axis (theta_h or x); weights u_m, offset Gamma, spacing tau
  ConstrainedGmm v;    ///< along the b axis (phi_h or y); weights v_n, offset Lambda, spacing sigma
  double rho_s = 1.0;  ///< total mass of the density (eq. 5)
};

/// Settings of one inner EM run.
struct EmSettings {
  int max_iterations = 100;
  /// Stop when the objective changes by less than tolerance * max(1, |L|) in one iteration.
  double tolerance = 1e-8;
  double prior_weight = 0.0;  ///< w_u relative to the unit-normalised data mass
  bool impute_missing = false;
  bool printed_appendix_update = false;
  bool direct_reference = false;  ///< use em_iteration_direct (benchmarks/tests only)
  /// Floors of tau and sigma (0 = only the numerical floor 1e-6). The fitter sets half the
  /// finest cell of each axis: the binned d cannot resolve a narrower component.
  double min_a_spacing = 0.0;
  double min_b_spacing = 0.0;
};

/// Outcome of one inner EM run.
struct EmReport {
  int iterations = 0;
  bool converged = false;
  bool failed = false;
  std::string reason;  ///< why it failed
  std::vector<double> objective_trace;
};

/// Sufficient statistics of one E-step (sums over cells of lambda * D times ...).
struct EmStatistics {
  Eigen::VectorXd s_a, first_a, second_a;  ///< per m: sum lambda D, ... * a', ... * a'^2
  Eigen::VectorXd s_b, first_b, second_b;  ///< per n: the same along b (unwrapped copies b')
  double cross_a = 0.0;  ///< sum lambda D n a' (only for the printed update)
  double cross_b = 0.0;  ///< sum lambda D m b' (only for the printed update)
  double log_likelihood = 0.0;  ///< sum D log f at the state the E-step used
};

/// Deterministic start from the marginals of `mass`: along a non-periodic axis the components
/// span the [tail_fraction, 1 - tail_fraction] quantiles of the marginal; along a periodic axis
/// they tile the period; weights follow the marginal (plus a small floor so no component
/// starts dead).
EmState initial_em_state(const DistributionGrid& grid, const Eigen::MatrixXd& mass, int m_count,
                         int n_count, double tail_fraction = 0.005);

/// initial_em_state for each tail fraction in {0.005, 0.025, 0.1, 0.2}, each improved by a
/// few EM iterations with `settings`; returns the one with the highest objective. Heavy-tailed
/// lobes need a wide start, sharp ones a narrow start; this choice is deterministic.
EmState best_initial_em_state(const ObservedDistribution& d, int m_count, int n_count,
                              const EmSettings& settings);

/// The mixture density f = (A u)(B v)^T on the cells (without rho_s).
Eigen::MatrixXd mixture_on_grid(const DistributionGrid& grid, const EmState& state);

/// L(Theta) of eq. 20 for fixed masses (see the file comment).
double map_objective(const DistributionGrid& grid, const Eigen::MatrixXd& mass,
                     const EmState& state, double prior_weight);

/// E-step, separable O(G + G_a M + G_b N).
EmStatistics e_step(const DistributionGrid& grid, const Eigen::MatrixXd& mass, const EmState& state);
/// E-step, direct O(G M N) with explicit responsibilities (reference).
EmStatistics e_step_direct(const DistributionGrid& grid, const Eigen::MatrixXd& mass,
                           const EmState& state);
/// Closed-form ECM M-step (see the file comment). The result's tau and sigma are kept in
/// [1e-6, ...] and sigma <= period for a periodic axis (both keep each step monotone because
/// the conditional objective is unimodal in tau and sigma).
EmState m_step(const EmStatistics& statistics, const EmState& previous, double prior_weight,
               bool printed_appendix_update, double min_a_spacing = 0.0,
               double min_b_spacing = 0.0);

/// One full iteration: e_step (or e_step_direct) then m_step, for fixed masses.
EmState em_iteration(const DistributionGrid& grid, const Eigen::MatrixXd& mass,
                     const EmState& state, double prior_weight, bool printed_appendix_update);
EmState em_iteration_direct(const DistributionGrid& grid, const Eigen::MatrixXd& mass,
                            const EmState& state, double prior_weight, bool printed_appendix_update);

/// Called after every iteration with (iteration, objective); return false to stop (cancel).
using EmIterationCallback = std::function<bool(int, double)>;

/// Runs the EM on `d`, starting from (and updating) `state`. The masses are normalised to
/// unit total first; on return state.rho_s is in the units of d. Never throws for numerical
/// trouble (the report says failed); returns with report.reason == "cancelled" when the callback
/// returns false.
EmReport run_em(const ObservedDistribution& d, EmState& state, const EmSettings& settings,
                const EmIterationCallback& on_iteration = {});

}  // namespace brdfmap
