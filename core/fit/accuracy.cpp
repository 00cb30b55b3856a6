// docs/method.md section 5 error measures.
#include "fit/accuracy.h"

#include <algorithm>
#include <cmath>

namespace brdfmap {

namespace {

struct Sums {
  double squared_error = 0.0;
  double squared_truth = 0.0;
  double squared_log = 0.0;
  std::size_t values = 0;
  std::size_t count = 0;
  std::size_t undefined = 0;

  RegionAccuracy finish() const {
    RegionAccuracy r;
    r.rel_rms_cos = squared_truth > 0.0 ? std::sqrt(squared_error / squared_truth) : 0.0;
    r.log_rms = values > 0 ? std::sqrt(squared_log / values) : 0.0;
    r.count = count;
    r.undefined = undefined;
    return r;
  }
};

}  // namespace

std::vector<DirectionPair> evaluation_directions(double theta_step_deg, double phi_step_deg) {
  std::vector<double> thetas, phis;
  for (double t = 0.5 * theta_step_deg; t < 90.0; t += theta_step_deg) thetas.push_back(degrees_to_radians(t));
  for (double p = 0.5 * phi_step_deg; p < 360.0; p += phi_step_deg) phis.push_back(degrees_to_radians(p));
  std::vector<DirectionPair> pairs;
  pairs.reserve(thetas.size() * thetas.size() * phis.size() * phis.size());
  for (double ti : thetas) {
    for (double pi : phis) {
      for (double to : thetas) {
        for (double po : phis) pairs.push_back({ti, pi, to, po});
      }
    }
  }
  return pairs;
}

AccuracyReport measure_accuracy(const BrdfFunction& candidate, const BrdfFunction& truth,
                                const std::vector<DirectionPair>& pairs, double theta_cutoff) {
  Sums observed, missing;
  for (const DirectionPair& p : pairs) {
    const Vec3 k1 = direction_from_spherical(p.theta_i, p.phi_i);
    const Vec3 k2 = direction_from_spherical(p.theta_o, p.phi_o);
    Sums& sums = std::max(p.theta_i, p.theta_o) > theta_cutoff ? missing : observed;
    const auto reference = truth.evaluate(k1, k2);
    if (!reference) continue;  // the truth is defined everywhere in practice; skip if not
    const auto value = candidate.evaluate(k1, k2);
    ++sums.count;
    if (!value) {
      ++sums.undefined;
      continue;
    }
    const double cosine = std::cos(p.theta_i);
    for (int c = 0; c < 3; ++c) {
      const double f = (*reference)[c] * cosine;
      const double f_hat = (*value)[c] * cosine;
      sums.squared_error += (f_hat - f) * (f_hat - f);
      sums.squared_truth += f * f;
      // log1p of a negative value below -1 is undefined; BRDFs are non-negative, clamp anyway.
      const double dl = std::log1p(std::max(f_hat, 0.0)) - std::log1p(std::max(f, 0.0));
      sums.squared_log += dl * dl;
      ++sums.values;
    }
  }
  return {observed.finish(), missing.finish()};
}

}  // namespace brdfmap
