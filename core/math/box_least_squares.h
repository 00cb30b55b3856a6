// The exact minimum of a small convex quadratic on a box: the amplitude and diffuse least
// squares of the Fresnel fit (fit/fresnel_fit.h), whose constraints become a box in suitable
// coordinates. For n <= 3 variables every active set is tried (3^n of them).
#pragma once

#include <array>
#include <functional>

namespace brdfmap {

using BoxPoint = std::array<double, 3>;

/// Minimise 0.5 x^T A x - b^T x over lo <= x <= hi, x in R^n, n = 1, 2 or 3. Entries beyond n
/// are unused. A must be symmetric (both triangles are read) and is meant to be positive
/// semi-definite. Bounds may be infinite.
struct BoxQuadratic {
  int n = 0;
  double a[3][3] = {};
  BoxPoint b{};
  BoxPoint lo{}, hi{};
};

struct BoxMinimum {
  bool found = false;  ///< false when no candidate had a finite value
  BoxPoint x{};
  double value = 0.0;  ///< the ranked value at x
};

/// For each choice of every variable free, at its lower or at its upper bound (skipping infinite
/// bounds), the stationary point of the free block; the feasible one of lowest value wins, the
/// first of equal ones in the order of the choices (variable 0 varies fastest: free, lower,
/// upper). A free block with a vanishing pivot or determinant is skipped: its minimum, if any,
/// lies on a bound too. `rank` scores the candidates: a caller that reports a residual in other
/// coordinates ranks by that residual, so the value it reports is the minimum of what it
/// reports (the two differ by rounding); empty ranks by the quadratic itself.
BoxMinimum minimize_box_quadratic(const BoxQuadratic& q,
                                  const std::function<double(const BoxPoint&)>& rank = {});

}  // namespace brdfmap
