// Golden-section search (math/golden_section.h): the minimum to the stated tolerance, probes
// inside the bracket, the probe bookkeeping a warm-starting cost relies on, and the tie rule.
#include <catch2/catch.hpp>

#include <cmath>
#include <vector>

#include "math/golden_section.h"

using namespace brdfmap;

TEST_CASE("golden section: finds the minimum of unimodal functions to the tolerance", "[math]") {
  struct Case {
    double (*f)(double);
    double lo, hi, minimum;
  };
  const Case cases[] = {
      {[](double x) { return (x - 0.3) * (x - 0.3); }, -1.0, 2.0, 0.3},
      {[](double x) { return std::exp(x) - 2.0 * x; }, 0.0, 3.0, std::log(2.0)},
      {[](double x) { return std::fabs(x + 1.25); }, -4.0, 1.0, -1.25},       // a kink
      {[](double x) { return -std::sin(x); }, 0.0, 3.0, 0.5 * std::acos(-1.0)},  // asymmetric bracket
  };
  for (const Case& c : cases) {
    // Not below ~1e-8: near a smooth minimum the cost no longer tells probes that close apart.
    for (double tolerance : {1e-3, 1e-5, 1e-7}) {
      GoldenSectionOptions options;
      options.x_tolerance = tolerance;
      std::vector<double> probes;
      const GoldenSectionResult r = minimize_golden_section(
          [&](double x) {
            probes.push_back(x);
            return c.f(x);
          },
          c.lo, c.hi, options);
      CHECK(std::fabs(r.x - c.minimum) <= tolerance);
      CHECK(r.value == c.f(r.x));
      CHECK(r.evaluations == static_cast<int>(probes.size()));
      for (double x : probes) {
        CHECK(x > c.lo);
        CHECK(x < c.hi);
      }
    }
  }
}

TEST_CASE("golden section: a minimum at the end of the bracket is approached from inside", "[math]") {
  GoldenSectionOptions options;
  options.x_tolerance = 1e-7;
  const GoldenSectionResult up = minimize_golden_section([](double x) { return x; }, 1.0, 2.0, options);
  CHECK(up.x > 1.0);
  CHECK(up.x - 1.0 <= 1e-7);
  const GoldenSectionResult down = minimize_golden_section([](double x) { return -x; }, 1.0, 2.0, options);
  CHECK(down.x < 2.0);
  CHECK(2.0 - down.x <= 1e-7);
}

TEST_CASE("golden section: a fixed number of reductions shrinks the bracket by the golden ratio", "[math]") {
  const double ratio = 0.5 * (std::sqrt(5.0) - 1.0);
  for (int steps : {0, 1, 5, 20}) {
    GoldenSectionOptions options;
    options.max_iterations = steps;
    const GoldenSectionResult r =
        minimize_golden_section([](double x) { return (x - 0.7) * (x - 0.7); }, 0.0, 1.0, options);
    CHECK(r.evaluations == steps + 2);
    // The final bracket is ratio^(steps + 1) wide and holds the minimum and the returned probe.
    CHECK(std::fabs(r.x - 0.7) <= std::pow(ratio, steps + 1) + 1e-15);
  }
}

TEST_CASE("golden section: each new probe is told the probe kept beside it", "[math]") {
  std::vector<GoldenSectionProbe> seen;
  std::vector<double> values;
  GoldenSectionOptions options;
  options.x_tolerance = 1e-4;
  const GoldenSectionResult r = minimize_golden_section(
      [&](const GoldenSectionProbe& p) {
        CHECK(p.index == static_cast<int>(seen.size()));
        seen.push_back(p);
        values.push_back(std::cosh(p.x - 0.2));
        return values.back();
      },
      -1.0, 1.0, options);
  REQUIRE(seen.size() >= 3);
  CHECK(seen[0].beside == -1);
  CHECK(seen[1].beside == -1);
  for (std::size_t i = 2; i < seen.size(); ++i) {
    const int kept = seen[i].beside;
    REQUIRE(kept >= 0);
    REQUIRE(kept < seen[i].index);
    // The kept probe is the better of the previous pair, so the best value seen so far.
    for (std::size_t j = 0; j < i; ++j) CHECK(values[kept] <= values[j]);
    // Golden section places the new probe at ratio^2 of the new bracket from the kept one's side:
    // it is the kept probe's neighbour, closer to it than any older probe on that side.
    for (std::size_t j = 0; j < i; ++j) {
      if (static_cast<int>(j) == kept) continue;
      const bool same_side = (seen[j].x - seen[kept].x) * (seen[i].x - seen[kept].x) > 0.0;
      if (same_side) CHECK(std::fabs(seen[i].x - seen[kept].x) < std::fabs(seen[j].x - seen[kept].x));
    }
  }
  CHECK(r.value == values[r.index]);
  CHECK(r.x == seen[r.index].x);
}

TEST_CASE("golden section: a flat cost ends where the tie rule sends it", "[math]") {
  GoldenSectionOptions options;
  options.x_tolerance = 1e-6;
  options.ties_keep_left = true;
  CHECK(minimize_golden_section([](double) { return 1.0; }, 0.0, 1.0, options).x < 1e-6);
  options.ties_keep_left = false;
  CHECK(minimize_golden_section([](double) { return 1.0; }, 0.0, 1.0, options).x > 1.0 - 1e-6);
}
