#include "math/golden_section.h"

#include <cmath>

namespace brdfmap {

GoldenSectionResult minimize_golden_section(const std::function<double(const GoldenSectionProbe&)>& cost,
                                            double lo, double hi, const GoldenSectionOptions& options) {
  const double ratio = 0.5 * (std::sqrt(5.0) - 1.0);
  int evaluations = 0;
  auto probe = [&](double x, int beside) {
    const GoldenSectionProbe p{x, evaluations++, beside};
    return cost(p);
  };
  double a = lo, b = hi;
  // c < d inside [a, b]; ic, id are their probe indices.
  double c = b - ratio * (b - a), d = a + ratio * (b - a);
  int ic = 0, id = 1;
  double fc = probe(c, -1);
  double fd = probe(d, -1);
  // Written so that a NaN at either probe keeps the right one (both comparisons are false).
  auto keep_left = [&] { return options.ties_keep_left ? fc <= fd : fc < fd; };
  for (int iteration = 0; iteration < options.max_iterations && b - a > options.x_tolerance; ++iteration) {
    if (keep_left()) {
      b = d;
      d = c;
      fd = fc;
      id = ic;
      c = b - ratio * (b - a);
      ic = evaluations;
      fc = probe(c, id);
    } else {
      a = c;
      c = d;
      fc = fd;
      ic = id;
      d = a + ratio * (b - a);
      id = evaluations;
      fd = probe(d, ic);
    }
  }
  GoldenSectionResult result;
  const bool left = keep_left();
  result.x = left ? c : d;
  result.value = left ? fc : fd;
  result.index = left ? ic : id;
  result.evaluations = evaluations;
  return result;
}

GoldenSectionResult minimize_golden_section(const std::function<double(double)>& cost, double lo, double hi,
                                            const GoldenSectionOptions& options) {
  return minimize_golden_section([&](const GoldenSectionProbe& p) { return cost(p.x); }, lo, hi, options);
}

}  // namespace brdfmap
