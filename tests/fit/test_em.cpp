// Inner MAP-EM properties: monotone objective for fixed d, the erratum, the separable
// computation against the direct O(G M N) reference, normalisation and positivity.
#include <catch2/catch.hpp>

#include <cmath>
#include <cstdio>

#include "fit/em_fitter.h"
#include "fit/observed_distribution.h"

using namespace brdfmap;

namespace {

/// A synthetic observed distribution on `grid`: a sum of two anisotropic bumps, optionally
/// with a hole (unobserved cells) where the a-coordinate exceeds `hole_above`.
ObservedDistribution synthetic_distribution(const DistributionGrid& grid, double hole_above) {
  ObservedDistribution d;
  d.grid = grid;
  d.value = Eigen::MatrixXd::Zero(grid.a_count(), grid.b_count());
  d.observed = Eigen::MatrixXd::Zero(grid.a_count(), grid.b_count());
  d.counts = Eigen::MatrixXd::Zero(grid.a_count(), grid.b_count());
  for (int i = 0; i < grid.a_count(); ++i) {
    for (int j = 0; j < grid.b_count(); ++j) {
      const double a = grid.a_nodes[i];
      const double b = grid.b_nodes[j];
      if (grid.form == DensityForm::separable && a < 0.0) continue;  // padding: never observed
      if (a > hole_above) continue;
      const double db = grid.b_period > 0.0 ? std::sin(0.5 * (b - 1.0)) : (b - 0.1);
      const double value = std::exp(-a * a / 0.02 - db * db / 0.3) +
                           0.3 * std::exp(-(a - 0.3) * (a - 0.3) / 0.05);
      d.value(i, j) = value;
      d.observed(i, j) = 1.0;
      d.counts(i, j) = 1.0;
    }
  }
  return d;
}

std::vector<ObservedDistribution> test_inputs() {
  return {synthetic_distribution(make_separable_grid(36, 32, kTwoPi), 10.0),
          synthetic_distribution(make_separable_grid(30, 24, kPi), 1.1),
          synthetic_distribution(make_rotated_grid(DensityForm::projected_disk, 40, 36, 0.3), 10.0),
          synthetic_distribution(make_rotated_grid(DensityForm::slope_space, 40, 36, 0.0), 10.0)};
}

}  // namespace

TEST_CASE("MAP objective never decreases across inner EM iterations (fixed d)", "[em]") {
  int input_index = 0;
  for (const ObservedDistribution& d : test_inputs()) {
    const Eigen::MatrixXd mass = d.mass() / d.mass().sum();
    for (double prior_weight : {0.0, 0.05, 1.0}) {
      EmState state = initial_em_state(d.grid, mass, 12, 10);
      double previous = map_objective(d.grid, mass, state, prior_weight);
      double first = previous;
      for (int it = 0; it < 60; ++it) {
        state = em_iteration(d.grid, mass, state, prior_weight, false);
        const double objective = map_objective(d.grid, mass, state, prior_weight);
        INFO("input " << input_index << " prior_weight " << prior_weight << " iteration " << it);
        REQUIRE(std::isfinite(objective));
        REQUIRE(objective >= previous - 1e-10 * std::fabs(previous));
        previous = objective;
      }
      // And it actually climbs (the test would pass trivially for a frozen state).
      CHECK(previous > first + 1e-3);
    }
    ++input_index;
  }
}

TEST_CASE("run_em keeps u, v normalised and tau, sigma positive in every missing mode", "[em]") {
  for (const ObservedDistribution& d : test_inputs()) {
    for (int mode = 0; mode < 3; ++mode) {
      EmSettings settings;
      settings.max_iterations = 80;
      settings.prior_weight = mode == 1 ? 0.0 : 0.05;
      settings.impute_missing = mode != 0;
      EmState state = initial_em_state(d.grid, d.mass(), 12, 10);
      const EmReport report = run_em(d, state, settings);
      REQUIRE_FALSE(report.failed);
      double su = 0.0, sv = 0.0;
      for (double w : state.u.weights) {
        REQUIRE(w >= 0.0);
        su += w;
      }
      for (double w : state.v.weights) {
        REQUIRE(w >= 0.0);
        sv += w;
      }
      CHECK(su == Approx(1.0).epsilon(1e-9));
      CHECK(sv == Approx(1.0).epsilon(1e-9));
      CHECK(state.u.spacing > 0.0);
      CHECK(state.v.spacing > 0.0);
      CHECK(std::isfinite(state.rho_s));
      CHECK(state.rho_s > 0.0);
      for (double o : report.objective_trace) REQUIRE(std::isfinite(o));
    }
  }
}

TEST_CASE("separable EM iteration equals the direct O(G M N) reference", "[em]") {
  for (const ObservedDistribution& d : test_inputs()) {
    const Eigen::MatrixXd mass = d.mass() / d.mass().sum();
    for (bool printed : {false, true}) {
      EmState state = initial_em_state(d.grid, mass, 8, 7);
      // Move away from the symmetric start first so every statistic is exercised.
      for (int it = 0; it < 3; ++it) state = em_iteration(d.grid, mass, state, 0.05, false);
      const EmStatistics fast = e_step(d.grid, mass, state);
      const EmStatistics slow = e_step_direct(d.grid, mass, state);
      const double scale = fast.s_a.sum();
      CHECK((fast.s_a - slow.s_a).cwiseAbs().maxCoeff() <= 1e-10 * scale);
      CHECK((fast.first_a - slow.first_a).cwiseAbs().maxCoeff() <= 1e-10 * (1.0 + fast.first_a.cwiseAbs().maxCoeff()));
      CHECK((fast.second_a - slow.second_a).cwiseAbs().maxCoeff() <= 1e-10 * (1.0 + fast.second_a.cwiseAbs().maxCoeff()));
      CHECK((fast.s_b - slow.s_b).cwiseAbs().maxCoeff() <= 1e-10 * scale);
      CHECK((fast.first_b - slow.first_b).cwiseAbs().maxCoeff() <= 1e-10 * (1.0 + fast.first_b.cwiseAbs().maxCoeff()));
      CHECK((fast.second_b - slow.second_b).cwiseAbs().maxCoeff() <= 1e-10 * (1.0 + fast.second_b.cwiseAbs().maxCoeff()));
      CHECK(std::fabs(fast.cross_a - slow.cross_a) <= 1e-10 * (1.0 + std::fabs(fast.cross_a)));
      CHECK(std::fabs(fast.cross_b - slow.cross_b) <= 1e-10 * (1.0 + std::fabs(fast.cross_b)));
      CHECK(fast.log_likelihood == Approx(slow.log_likelihood).epsilon(1e-12));
      const EmState a = em_iteration(d.grid, mass, state, 0.05, printed);
      const EmState b = em_iteration_direct(d.grid, mass, state, 0.05, printed);
      CHECK(a.u.spacing == Approx(b.u.spacing).epsilon(1e-10));
      CHECK(a.v.spacing == Approx(b.v.spacing).epsilon(1e-10));
      CHECK(a.u.offset == Approx(b.u.offset).epsilon(1e-10).margin(1e-12));
      CHECK(a.v.offset == Approx(b.v.offset).epsilon(1e-10).margin(1e-12));
      for (int m = 0; m < a.u.size(); ++m) CHECK(a.u.weights[m] == Approx(b.u.weights[m]).margin(1e-12));
      for (int n = 0; n < a.v.size(); ++n) CHECK(a.v.weights[n] == Approx(b.v.weights[n]).margin(1e-12));
    }
  }
}

TEST_CASE("the printed appendix update (n in mu) is measurably worse than the corrected one", "[em][erratum]") {
  // Do not "fix" the tau/sigma updates back to the paper's appendix: with n in mu (and m in
  // xi) the objective stops rising monotonically and ends far below the corrected update's.
  int worse = 0;
  int input_index = 0;
  for (const ObservedDistribution& d : test_inputs()) {
    const Eigen::MatrixXd mass = d.mass() / d.mass().sum();
    EmState corrected = initial_em_state(d.grid, mass, 12, 10);
    EmState printed = corrected;
    bool printed_decreased = false;
    double previous_printed = map_objective(d.grid, mass, printed, 0.0);
    for (int it = 0; it < 100; ++it) {
      corrected = em_iteration(d.grid, mass, corrected, 0.0, false);
      printed = em_iteration(d.grid, mass, printed, 0.0, true);
      const double o = map_objective(d.grid, mass, printed, 0.0);
      if (!(o >= previous_printed - 1e-10 * std::fabs(previous_printed))) printed_decreased = true;
      previous_printed = o;
    }
    const double objective_corrected = map_objective(d.grid, mass, corrected, 0.0);
    const double objective_printed = map_objective(d.grid, mass, printed, 0.0);
    std::printf("erratum input %d: objective corrected %.6f, printed %.6f (printed %s)\n",
                input_index++, objective_corrected, objective_printed,
                printed_decreased ? "decreased at some iteration" : "stayed monotone");
    if (!std::isfinite(objective_printed) || objective_printed < objective_corrected - 1e-3 ||
        printed_decreased) {
      ++worse;
    }
    CHECK(!(objective_printed > objective_corrected + 1e-9));
  }
  CHECK(worse >= 3);
}
