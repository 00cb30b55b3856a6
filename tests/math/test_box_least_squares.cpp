// Box-constrained quadratic minimum (math/box_least_squares.h) on random positive definite
// problems with n = 1, 2, 3: the unconstrained solution when it is inside the box, a bound when it
// is not, the optimality conditions, and no point of a dense grid over the box doing better.
#include <catch2/catch.hpp>

#include <Eigen/Dense>
#include <cmath>
#include <random>

#include "math/box_least_squares.h"

using namespace brdfmap;

namespace {

BoxQuadratic random_problem(int n, std::mt19937_64& rng) {
  std::normal_distribution<double> normal(0.0, 1.0);
  Eigen::MatrixXd m(n, n);
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j < n; ++j) m(i, j) = normal(rng);
  }
  const Eigen::MatrixXd a = m * m.transpose() + 0.1 * Eigen::MatrixXd::Identity(n, n);
  BoxQuadratic q;
  q.n = n;
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j < n; ++j) q.a[i][j] = a(i, j);
    q.b[i] = 2.0 * normal(rng);
  }
  return q;
}

Eigen::VectorXd unconstrained(const BoxQuadratic& q) {
  Eigen::MatrixXd a(q.n, q.n);
  Eigen::VectorXd b(q.n);
  for (int i = 0; i < q.n; ++i) {
    for (int j = 0; j < q.n; ++j) a(i, j) = q.a[i][j];
    b(i) = q.b[i];
  }
  return a.ldlt().solve(b);
}

double value(const BoxQuadratic& q, const BoxPoint& x) {
  double v = 0.0;
  for (int i = 0; i < q.n; ++i) {
    v -= q.b[i] * x[i];
    for (int j = 0; j < q.n; ++j) v += 0.5 * x[i] * q.a[i][j] * x[j];
  }
  return v;
}

/// Feasible, and the gradient A x - b vanishes along free variables and points out of the box
/// at active bounds (the KKT conditions of a convex problem: x is the minimum).
void check_optimal(const BoxQuadratic& q, const BoxMinimum& m) {
  REQUIRE(m.found);
  CHECK(m.value == Approx(value(q, m.x)).margin(1e-12));
  for (int i = 0; i < q.n; ++i) {
    CHECK(m.x[i] >= q.lo[i]);
    CHECK(m.x[i] <= q.hi[i]);
    double g = -q.b[i];
    for (int j = 0; j < q.n; ++j) g += q.a[i][j] * m.x[j];
    const double scale = 1e-9 * (1.0 + std::fabs(q.b[i]) + std::fabs(q.a[i][i]));
    if (m.x[i] == q.lo[i]) {
      CHECK(g >= -scale);
    } else if (m.x[i] == q.hi[i]) {
      CHECK(g <= scale);
    } else {
      CHECK(std::fabs(g) <= scale);
    }
  }
}

}  // namespace

TEST_CASE("box least squares: an interior minimum is the unconstrained solution", "[math]") {
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> margin(0.1, 2.0);
  for (int n = 1; n <= 3; ++n) {
    for (int trial = 0; trial < 200; ++trial) {
      BoxQuadratic q = random_problem(n, rng);
      const Eigen::VectorXd x = unconstrained(q);
      for (int i = 0; i < n; ++i) {
        q.lo[i] = x(i) - margin(rng);
        q.hi[i] = trial % 3 == 0 ? INFINITY : x(i) + margin(rng);
      }
      const BoxMinimum m = minimize_box_quadratic(q);
      check_optimal(q, m);
      for (int i = 0; i < n; ++i) CHECK(m.x[i] == Approx(x(i)).margin(1e-9));
    }
  }
}

TEST_CASE("box least squares: a minimum outside the box puts variables on its bounds", "[math]") {
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> offset(0.5, 3.0), width(0.1, 2.0);
  for (int n = 1; n <= 3; ++n) {
    for (int trial = 0; trial < 200; ++trial) {
      BoxQuadratic q = random_problem(n, rng);
      const Eigen::VectorXd x = unconstrained(q);
      // The whole box above (or below) the unconstrained minimum in every variable.
      const bool above = trial % 2 == 0;
      for (int i = 0; i < n; ++i) {
        const double near = above ? x(i) + offset(rng) : x(i) - offset(rng);
        q.lo[i] = above ? near : near - width(rng);
        q.hi[i] = above ? near + width(rng) : near;
      }
      const BoxMinimum m = minimize_box_quadratic(q);
      check_optimal(q, m);
      int on_bound = 0;
      for (int i = 0; i < n; ++i) on_bound += m.x[i] == q.lo[i] || m.x[i] == q.hi[i];
      CHECK(on_bound >= 1);
      // In one variable the minimum is the bound nearest the unconstrained one.
      if (n == 1) CHECK(m.x[0] == (above ? q.lo[0] : q.hi[0]));
    }
  }
}

TEST_CASE("box least squares: no point of a dense grid over the box is better", "[math]") {
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> corner(-2.0, 1.0), width(0.2, 2.5);
  for (int n = 1; n <= 3; ++n) {
    const int steps = n == 3 ? 40 : 200;
    for (int trial = 0; trial < 30; ++trial) {
      BoxQuadratic q = random_problem(n, rng);
      for (int i = 0; i < n; ++i) {
        q.lo[i] = corner(rng);
        q.hi[i] = q.lo[i] + width(rng);
      }
      const BoxMinimum m = minimize_box_quadratic(q);
      check_optimal(q, m);
      double grid_best = INFINITY;
      BoxPoint grid_x{};
      const int points = n == 1 ? steps + 1 : (n == 2 ? (steps + 1) * (steps + 1) : (steps + 1) * (steps + 1) * (steps + 1));
      for (int k = 0; k < points; ++k) {
        BoxPoint x{};
        for (int i = 0, rest = k; i < n; ++i, rest /= steps + 1) {
          x[i] = q.lo[i] + (q.hi[i] - q.lo[i]) * (rest % (steps + 1)) / steps;
        }
        const double v = value(q, x);
        if (v < grid_best) {
          grid_best = v;
          grid_x = x;
        }
      }
      CHECK(m.value <= grid_best + 1e-12);
      // The grid's best is the minimum to within the grid's spacing.
      for (int i = 0; i < n; ++i) CHECK(std::fabs(m.x[i] - grid_x[i]) <= 2.0 * (q.hi[i] - q.lo[i]) / steps + 1e-2);
    }
  }
}

TEST_CASE("box least squares: a ranking function decides between the candidates", "[math]") {
  // x in [0, 1]: the quadratic's minimum is at 0.25, but the ranking prefers large x.
  BoxQuadratic q;
  q.n = 1;
  q.a[0][0] = 4.0;
  q.b[0] = 1.0;
  q.lo[0] = 0.0;
  q.hi[0] = 1.0;
  CHECK(minimize_box_quadratic(q).x[0] == Approx(0.25));
  const BoxMinimum m = minimize_box_quadratic(q, [](const BoxPoint& x) { return -x[0]; });
  CHECK(m.x[0] == 1.0);
  CHECK(m.value == -1.0);
  // Nothing finite to rank: not found.
  CHECK_FALSE(minimize_box_quadratic(q, [](const BoxPoint&) { return NAN; }).found);
}
