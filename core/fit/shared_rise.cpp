// One Fresnel rise for every channel (shared_rise.h).
#include "fit/shared_rise.h"

#include <algorithm>
#include <initializer_list>
#include <limits>

namespace brdfmap {

namespace {

/// The normal equations of the untied parameters turned into those of the tied ones: with
/// T = d(untied) / d(tied), which `tie` fills from the identity, jtj -> T' jtj T, jtr -> T' jtr.
template <class Tie>
void reduce_tied(Eigen::MatrixXd& jtj, Eigen::VectorXd& jtr, Tie tie) {
  const Eigen::Index n = jtr.size();
  Eigen::MatrixXd t = Eigen::MatrixXd::Identity(n, n);
  tie(t);
  jtj = t.transpose() * jtj * t;
  jtr = t.transpose() * jtr;
}

/// Untied slot `slot` is no parameter of its own: it moves with the tied columns `columns`.
void follows(Eigen::MatrixXd& t, int slot, std::initializer_list<int> columns) {
  t(slot, slot) = 0.0;
  for (int column : columns) t(slot, column) = 1.0;
}

}  // namespace

void reduce_to_shared_rise(Eigen::MatrixXd& jtj, Eigen::VectorXd& jtr, RiseSlots slots) {
  // g_c = a_c + b moves with a_c and with b (held in g_0's column); g_1, g_2 are no parameters.
  reduce_tied(jtj, jtr, [slots](Eigen::MatrixXd& t) {
    for (int c = 0; c < 3; ++c) follows(t, slots.grazing + c, {slots.normal + c, slots.grazing});
  });
}

SharedRiseTie tie_shared_rise(Eigen::MatrixXd& jtj, Eigen::VectorXd& jtr, const Eigen::VectorXd& x,
                              RiseSlots slots, bool bounded) {
  reduce_to_shared_rise(jtj, jtr, slots);
  SharedRiseTie tie;
  tie.rise = shared_rise_of(x, slots);
  shared_rise_bounds(x, slots, bounded, tie.lo, tie.hi);
  const int b = slots.grazing;
  // The descent is -jtr: jtr[b] < 0 pushes b up, > 0 down. On a bound within rounding (the
  // previous step's b, 1 - a_k, is that bound to the last bit or two).
  constexpr double kOnBound = 1e-12;
  const bool top = tie.rise >= tie.hi - kOnBound && jtr[b] < 0.0;
  const bool bottom = !top && tie.rise <= tie.lo + kOnBound && jtr[b] > 0.0;
  if (!top && !bottom) return tie;
  int k = slots.normal;
  for (int c = 1; c < 3; ++c) {
    const double a = x[slots.normal + c];
    if (top ? a > x[k] : a < x[k]) k = slots.normal + c;
  }
  tie.follows = k;
  tie.top = top;
  // S = d(tied) / d(tied without b): identity, b = const - a_k, b no parameter of its own.
  const Eigen::Index n = jtr.size();
  Eigen::MatrixXd s = Eigen::MatrixXd::Identity(n, n);
  s(b, b) = 0.0;
  s(b, k) = -1.0;
  jtj = s.transpose() * jtj * s;
  jtr = s.transpose() * jtr;
  return tie;
}

void impose_tied_step(Eigen::VectorXd& trial, const Eigen::VectorXd& step,
                      const SharedRiseTie& tie, RiseSlots slots, bool bounded) {
  // On the bound: b is the bound at the trial's a_k (clamped again below should another channel
  // now set it).
  const double b = tie.follows < 0 ? tie.rise + step[slots.grazing] : tie.top ? 1.0 - trial[tie.follows] : -trial[tie.follows];
  impose_shared_rise(trial, b, slots, bounded);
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

void reduce_to_neutral_amplitude(Eigen::MatrixXd& jtj, Eigen::VectorXd& jtr, RiseSlots slots) {
  // a_c follows a_0's column and g_c g_0's; the other slots of both are no parameters.
  reduce_tied(jtj, jtr, [slots](Eigen::MatrixXd& t) {
    for (int c = 1; c < 3; ++c) {
      follows(t, slots.normal + c, {slots.normal});
      follows(t, slots.grazing + c, {slots.grazing});
    }
  });
}

void impose_neutral_amplitude(Eigen::VectorXd& x, RiseSlots slots) {
  for (int c = 1; c < 3; ++c) {
    x[slots.normal + c] = x[slots.normal];
    x[slots.grazing + c] = x[slots.grazing];
  }
}

void start_neutral_amplitude(Eigen::VectorXd& x, RiseSlots slots) {
  x[slots.normal] = (x[slots.normal] + x[slots.normal + 1] + x[slots.normal + 2]) / 3.0;
  x[slots.grazing] = (x[slots.grazing] + x[slots.grazing + 1] + x[slots.grazing + 2]) / 3.0;
  impose_neutral_amplitude(x, slots);
}

}  // namespace brdfmap
