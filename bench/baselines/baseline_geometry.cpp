#include "baselines/baseline_geometry.h"

#include <cmath>

#include "math/errors.h"

namespace brdfmap::bench {

std::vector<PreparedSample> prepare_samples(const BrdfTable& table) {
  std::vector<PreparedSample> prepared;
  prepared.reserve(table.samples.size());
  for (const BrdfSample& sample : table.samples) {
    if (sample.missing) continue;
    PreparedSample p;
    p.k1 = direction_from_spherical(sample.theta_i, sample.phi_i);
    p.k2 = direction_from_spherical(sample.theta_o, sample.phi_o);
    // Why: at or below the horizon the microfacet terms divide by cos theta = 0.
    if (p.k1.z <= 1e-6 || p.k2.z <= 1e-6) continue;
    p.h = half_vector(p.k1, p.k2);
    p.cos_theta_i = p.k1.z;
    p.cos_theta_o = p.k2.z;
    p.cos_k_h = p.k1.dot(p.h);
    p.value = sample.value;
    if (table.channel_count == 1) p.value = {sample.value[0], sample.value[0], sample.value[0]};
    bool finite = true;
    for (double v : p.value) finite = finite && std::isfinite(v);
    if (!finite) continue;
    prepared.push_back(p);
  }
  if (prepared.empty()) {
    throw InvalidArgument("baseline fit: the table has no observed sample above the horizon");
  }
  return prepared;
}

NonNegativePair fit_non_negative_pair(const std::vector<double>& x, const std::vector<double>& y,
                                      const std::vector<double>& w) {
  double s_w = 0.0, s_x = 0.0, s_xx = 0.0, s_y = 0.0, s_xy = 0.0;
  for (std::size_t i = 0; i < x.size(); ++i) {
    s_w += w[i];
    s_x += w[i] * x[i];
    s_xx += w[i] * x[i] * x[i];
    s_y += w[i] * y[i];
    s_xy += w[i] * x[i] * y[i];
  }
  NonNegativePair best;
  double best_cost = 0.0;  // cost relative to Σ w y² (constant term dropped)
  auto cost = [&](double a, double b) {
    return a * a * s_w + b * b * s_xx + 2.0 * a * b * s_x - 2.0 * a * s_y - 2.0 * b * s_xy;
  };
  const double det = s_w * s_xx - s_x * s_x;
  // Why: a degenerate design (all x equal) has no unique joint solution; try the faces only.
  if (det > 1e-300) {
    const double a = (s_xx * s_y - s_x * s_xy) / det;
    const double b = (s_w * s_xy - s_x * s_y) / det;
    if (a >= 0.0 && b >= 0.0) return {a, b};
  }
  // Faces of the non-negative quadrant: b = 0, a = 0, and the origin.
  const double a_only = s_w > 0.0 ? std::max(0.0, s_y / s_w) : 0.0;
  const double b_only = s_xx > 0.0 ? std::max(0.0, s_xy / s_xx) : 0.0;
  best = {0.0, 0.0};
  best_cost = 0.0;
  if (cost(a_only, 0.0) < best_cost) { best = {a_only, 0.0}; best_cost = cost(a_only, 0.0); }
  if (cost(0.0, b_only) < best_cost) { best = {0.0, b_only}; }
  return best;
}

}  // namespace brdfmap::bench
