#include "math/nelder_mead.h"

#include <algorithm>
#include <cmath>
#include <numeric>

namespace brdfmap {

NelderMeadResult minimize_nelder_mead(const std::function<double(const std::vector<double>&)>& cost,
                                      const std::vector<double>& start, const std::vector<double>& step,
                                      double x_tolerance, int max_iterations) {
  const std::size_t n = start.size();
  NelderMeadResult result;
  auto f = [&](const std::vector<double>& x) {
    ++result.evaluations;
    const double v = cost(x);
    return std::isfinite(v) ? v : INFINITY;
  };
  std::vector<std::vector<double>> simplex(n + 1, start);
  for (std::size_t k = 0; k < n; ++k) simplex[k + 1][k] += step[k];
  std::vector<double> value(n + 1);
  for (std::size_t k = 0; k <= n; ++k) value[k] = f(simplex[k]);
  std::vector<std::size_t> order(n + 1);
  for (int iteration = 0; iteration < max_iterations; ++iteration) {
    std::iota(order.begin(), order.end(), 0);
    std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return value[a] < value[b]; });
    const std::size_t lo = order[0], hi = order[n], second = order[n - 1];
    double spread = 0.0;
    for (std::size_t k = 0; k < n; ++k) {
      double mn = simplex[0][k], mx = simplex[0][k];
      for (std::size_t j = 1; j <= n; ++j) {
        mn = std::min(mn, simplex[j][k]);
        mx = std::max(mx, simplex[j][k]);
      }
      spread += mx - mn;
    }
    if (spread < x_tolerance) break;
    std::vector<double> centre(n, 0.0);
    for (std::size_t j = 0; j <= n; ++j) {
      if (j == hi) continue;
      for (std::size_t k = 0; k < n; ++k) centre[k] += simplex[j][k] / static_cast<double>(n);
    }
    auto along = [&](double t) {
      std::vector<double> x(n);
      for (std::size_t k = 0; k < n; ++k) x[k] = centre[k] + t * (simplex[hi][k] - centre[k]);
      return x;
    };
    const std::vector<double> reflected = along(-1.0);
    const double fr = f(reflected);
    if (fr < value[lo]) {
      const std::vector<double> expanded = along(-2.0);
      const double fe = f(expanded);
      if (fe < fr) {
        simplex[hi] = expanded;
        value[hi] = fe;
      } else {
        simplex[hi] = reflected;
        value[hi] = fr;
      }
    } else if (fr < value[second]) {
      simplex[hi] = reflected;
      value[hi] = fr;
    } else {
      const std::vector<double> contracted = along(fr < value[hi] ? -0.5 : 0.5);
      const double fc = f(contracted);
      if (fc < std::min(fr, value[hi])) {
        simplex[hi] = contracted;
        value[hi] = fc;
      } else {
        for (std::size_t j = 0; j <= n; ++j) {
          if (j == lo) continue;
          for (std::size_t k = 0; k < n; ++k) simplex[j][k] = 0.5 * (simplex[j][k] + simplex[lo][k]);
          value[j] = f(simplex[j]);
        }
      }
    }
  }
  const std::size_t best = static_cast<std::size_t>(std::min_element(value.begin(), value.end()) - value.begin());
  result.x = simplex[best];
  result.value = value[best];
  return result;
}

}  // namespace brdfmap
