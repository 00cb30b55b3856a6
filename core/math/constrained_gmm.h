// Constrained Gaussian mixtures (Kameoka's harmonic-clustering form; docs/method.md eq. 7-10):
//
//   u(x) = sum_{k=1..K} w_k N(x; offset + spacing k, spacing^2),   w_k >= 0, sum w_k = 1
//
// equally spaced means, spacing equal to the shared standard deviation. With period P > 0 every
// component is a wrapped Gaussian  N_P(x; mean, sd^2) = sum_j N(x + j P; mean, sd^2), a density
// on the circle of circumference P (used for phi; P = 2 pi or pi). Leaf math: no model or fit
// includes. Radians or slope units, whatever the caller's coordinate is.
#pragma once

#include <functional>
#include <vector>

#include <Eigen/Core>

#include "math/conventions.h"

namespace brdfmap {

/// N(x; mean, sd^2), the normal density.
double normal_density(double x, double mean, double sd);

/// The wrapped-Gaussian sums needed by the EM M-step for one component at one point:
/// density = sum_j N(x_j), first = sum_j x_j N(x_j), second = sum_j x_j^2 N(x_j) with
/// x_j = x + j P the unwrapped copies of x (only j = 0 when P = 0).
struct ComponentTerms {
  double density = 0.0;
  double first = 0.0;
  double second = 0.0;
};

/// ComponentTerms of N(.; mean, sd^2) (wrapped with `period` when period > 0) at x.
ComponentTerms component_terms(double x, double mean, double sd, double period);

/// N_k(x) of one component (wrapped when period > 0).
double component_density(double x, double mean, double sd, double period);

/// A constrained Gaussian mixture (eq. 7-10). Component k (1-based) has mean
/// offset + spacing * k and standard deviation spacing.
struct ConstrainedGmm {
  std::vector<double> weights;  ///< w_1..w_K, non-negative, summing to 1
  double offset = 0.0;          ///< Gamma (for u) or Lambda (for v)
  double spacing = 0.1;         ///< tau (for u) or sigma (for v), > 0
  double period = 0.0;          ///< > 0: wrapped components with this period; 0: plain

  int size() const { return static_cast<int>(weights.size()); }
  /// Mean of component k (1-based).
  double mean(int k) const { return offset + spacing * k; }
  /// The mixture density at x.
  double density(double x) const;

  /// Design matrices over `nodes`: design0(g, k-1) = N_k(x_g); when design1 / design2 are not
  /// null they receive the first / second unwrapped moments (ComponentTerms::first / second).
  void design(const std::vector<double>& nodes, Eigen::MatrixXd& design0,
              Eigen::MatrixXd* design1 = nullptr, Eigen::MatrixXd* design2 = nullptr) const;
};

/// A constrained mixture tabulated on a fine uniform grid and interpolated linearly: for
/// evaluating one mixture at very many points (the fitter's per-sample passes). The table spans
/// the components' means +- 9 spacings (one period when wrapped); outside it the density is 0.
/// With 4096 nodes the relative interpolation error is ~1e-5 of the peak.
class MixtureLookup {
 public:
  explicit MixtureLookup(const ConstrainedGmm& mixture, int nodes = 4096);
  /// Any function tabulated the same way on [lo, hi] (0 outside): the closed-form profile of
  /// the elliptical density (model/microfacet_density.h) takes the renderer's fast path too.
  MixtureLookup(const std::function<double(double)>& function, double lo, double hi, int nodes = 4096);
  /// Inline: the renderer and the fitter call it once per half vector.
  double operator()(double x) const {
    if (period_ > 0.0) x = wrap_angle(x, period_);
    // A product with the stored reciprocal instead of a division by step_; the node index can
    // differ from the quotient's only where x sits within one rounding of a node, where both
    // neighbouring interpolations agree to the last bits.
    const double t = (x - origin_) * inverse_step_;
    // Outside the tabulated span every component is beyond its cutoff: the density is 0.
    if (!(t >= 0.0) || t >= last_) return t == last_ ? values_.back() : 0.0;
    const std::size_t i = static_cast<std::size_t>(t);
    const double w = t - static_cast<double>(i);
    return values_[i] * (1.0 - w) + values_[i + 1] * w;
  }

 private:
  double origin_ = 0.0;
  double step_ = 1.0;
  double inverse_step_ = 1.0;  ///< 1 / step_
  double last_ = 0.0;          ///< index of the last node, as a double
  double period_ = 0.0;
  std::vector<double> values_;
};

}  // namespace brdfmap
