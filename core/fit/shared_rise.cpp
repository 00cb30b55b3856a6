// One Fresnel rise for every channel (shared_rise.h).
#include "fit/shared_rise.h"

#include <algorithm>
#include <limits>

namespace brdfmap {

void reduce_to_shared_rise(Eigen::MatrixXd& jtj, Eigen::VectorXd& jtr, RiseSlots slots) {
  const Eigen::Index n = jtr.size();
  // T = d(untied) / d(tied): identity, except that g_c = a_c + b moves with a_c and with b
  // (held in g_0's column), and g_1, g_2 are no parameters of their own.
  Eigen::MatrixXd t = Eigen::MatrixXd::Identity(n, n);
  for (int c = 0; c < 3; ++c) {
    const int a = slots.normal + c, g = slots.grazing + c;
    t(g, g) = 0.0;
    t(g, a) = 1.0;
    t(g, slots.grazing) = 1.0;
  }
  jtj = t.transpose() * jtj * t;
  jtr = t.transpose() * jtr;
}

void shared_rise_bounds(const Eigen::VectorXd& x, RiseSlots slots, bool bounded, double& lo, double& hi) {
  double a_min = x[slots.normal], a_max = x[slots.normal];
  for (int c = 1; c < 3; ++c) {
    a_min = std::min(a_min, x[slots.normal + c]);
    a_max = std::max(a_max, x[slots.normal + c]);
  }
  lo = -a_min;
  hi = bounded ? 1.0 - a_max : std::numeric_limits<double>::infinity();
}

double shared_rise_of(const Eigen::VectorXd& x, RiseSlots slots) {
  double sum = 0.0;
  for (int c = 0; c < 3; ++c) sum += x[slots.grazing + c] - x[slots.normal + c];
  return sum / 3.0;
}

void impose_shared_rise(Eigen::VectorXd& x, double b, RiseSlots slots, bool bounded) {
  double lo = 0.0, hi = 0.0;
  shared_rise_bounds(x, slots, bounded, lo, hi);
  const double rise = std::clamp(b, lo, std::max(lo, hi));
  for (int c = 0; c < 3; ++c) x[slots.grazing + c] = x[slots.normal + c] + rise;
}

}  // namespace brdfmap
