// A small Nelder-Mead simplex minimiser for a few smooth parameters (the closed-form profile's
// shape numbers, fit/closed_form_fit.h). Deterministic; no derivatives.
#pragma once

#include <functional>
#include <vector>

namespace brdfmap {

struct NelderMeadResult {
  std::vector<double> x;
  double value = 0.0;
  int evaluations = 0;
};

/// Minimises `cost` from `start`, the initial simplex spanned by `start` + step_k e_k. Stops
/// when the simplex is smaller than `x_tolerance` (sum of coordinate spreads) or after
/// `max_iterations`. Non-finite costs count as +infinity.
NelderMeadResult minimize_nelder_mead(const std::function<double(const std::vector<double>&)>& cost,
                                      const std::vector<double>& start, const std::vector<double>& step,
                                      double x_tolerance, int max_iterations);

}  // namespace brdfmap
