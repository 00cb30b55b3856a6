// Constrained Gaussian mixtures: plain and wrapped component densities and design matrices.
#include "math/constrained_gmm.h"

#include <algorithm>
#include <cmath>

#include "math/conventions.h"

namespace brdfmap {

namespace {

// Beyond this many standard deviations a Gaussian term is below 1e-18 of its peak; terms
// further away are skipped (they cannot change a double-precision sum).
constexpr double kCutoffSigmas = 9.0;

}  // namespace

double normal_density(double x, double mean, double sd) {
  const double z = (x - mean) / sd;
  return std::exp(-0.5 * z * z) / (sd * std::sqrt(kTwoPi));
}

ComponentTerms component_terms(double x, double mean, double sd, double period) {
  ComponentTerms terms;
  if (period <= 0.0) {
    const double value = normal_density(x, mean, sd);
    terms.density = value;
    terms.first = x * value;
    terms.second = x * x * value;
    return terms;
  }
  // Bring x to the copy nearest the mean, then add the neighbouring copies that lie within
  // the cutoff; a wide component (sd comparable to the period) needs several.
  const double shift = std::round((mean - x) / period);
  const double nearest = x + shift * period;
  const int reach = 1 + static_cast<int>(std::ceil(kCutoffSigmas * sd / period));
  for (int j = -reach; j <= reach; ++j) {
    const double xj = nearest + j * period;
    if (std::fabs(xj - mean) > kCutoffSigmas * sd && j != 0) continue;
    const double value = normal_density(xj, mean, sd);
    terms.density += value;
    terms.first += xj * value;
    terms.second += xj * xj * value;
  }
  return terms;
}

double component_density(double x, double mean, double sd, double period) {
  if (period <= 0.0) return normal_density(x, mean, sd);
  return component_terms(x, mean, sd, period).density;
}

double ConstrainedGmm::density(double x) const {
  double sum = 0.0;
  int first = 1;
  int last = size();
  if (period <= 0.0) {
    // Only components whose mean lies within the cutoff of x contribute; the means are
    // equally spaced, so that window is found directly (cost independent of the count).
    first = std::max(first, static_cast<int>(std::floor((x - offset) / spacing - kCutoffSigmas)));
    last = std::min(last, static_cast<int>(std::ceil((x - offset) / spacing + kCutoffSigmas)));
  }
  for (int k = first; k <= last; ++k) {
    const double w = weights[k - 1];
    if (w == 0.0) continue;
    sum += w * component_density(x, mean(k), spacing, period);
  }
  return sum;
}

void ConstrainedGmm::design(const std::vector<double>& nodes, Eigen::MatrixXd& design0,
                            Eigen::MatrixXd* design1, Eigen::MatrixXd* design2) const {
  const int rows = static_cast<int>(nodes.size());
  design0.resize(rows, size());
  if (design1) design1->resize(rows, size());
  if (design2) design2->resize(rows, size());
  for (int k = 1; k <= size(); ++k) {
    for (int g = 0; g < rows; ++g) {
      const ComponentTerms t = component_terms(nodes[g], mean(k), spacing, period);
      design0(g, k - 1) = t.density;
      if (design1) (*design1)(g, k - 1) = t.first;
      if (design2) (*design2)(g, k - 1) = t.second;
    }
  }
}

MixtureLookup::MixtureLookup(const ConstrainedGmm& mixture, int nodes) : period_(mixture.period) {
  double lo = 0.0;
  double hi = 0.0;
  if (period_ > 0.0) {
    hi = period_;
  } else {
    lo = mixture.mean(1) - kCutoffSigmas * mixture.spacing;
    hi = mixture.mean(mixture.size()) + kCutoffSigmas * mixture.spacing;
  }
  origin_ = lo;
  step_ = (hi - lo) / (nodes - 1);
  values_.resize(nodes);
  for (int i = 0; i < nodes; ++i) values_[i] = mixture.density(lo + i * step_);
  inverse_step_ = 1.0 / step_;
  last_ = static_cast<double>(nodes - 1);
}

MixtureLookup::MixtureLookup(const std::function<double(double)>& function, double lo, double hi, int nodes) {
  origin_ = lo;
  step_ = (hi - lo) / (nodes - 1);
  values_.resize(nodes);
  for (int i = 0; i < nodes; ++i) values_[i] = function(lo + i * step_);
  inverse_step_ = 1.0 / step_;
  last_ = static_cast<double>(nodes - 1);
}

}  // namespace brdfmap
