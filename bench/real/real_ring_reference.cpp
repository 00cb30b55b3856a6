// The normal-incidence ring reference (real_ring_reference.h).
#include "real/real_ring_reference.h"

#include <cmath>

#include "math/conventions.h"
#include "real/real_mirror_floor.h"

namespace brdfmap::bench {
namespace {

bool at_normal_incidence(const BrdfSample& s) { return s.theta_i <= degrees_to_radians(kMirrorToleranceDeg); }

}  // namespace

std::optional<RealScore> normal_ring_reference(const BrdfTable& table, const std::vector<RealFold>& folds,
                                               RingMean source) {
  const double tolerance = degrees_to_radians(kMirrorToleranceDeg);
  ErrorSums sums;
  bool any = false;
  for (const RealFold& fold : folds) {
    std::vector<std::size_t> ring_rows;  // the fold's training (held-out) rows at theta_i = 0
    std::vector<std::size_t> training_ring;
    for (std::size_t t : fold.training) {
      if (at_normal_incidence(table.samples[t])) training_ring.push_back(t);
    }
    for (std::size_t t : source == RingMean::training ? fold.training : fold.held) {
      if (at_normal_incidence(table.samples[t])) ring_rows.push_back(t);
    }
    // A ring the training rows do not reach has no isotropic prediction from them.
    auto trained = [&](double theta_o) {
      for (std::size_t t : training_ring) {
        if (std::abs(table.samples[t].theta_o - theta_o) <= tolerance) return true;
      }
      return false;
    };
    std::vector<std::optional<Rgb>> predicted(fold.held.size());
    for (std::size_t r = 0; r < fold.held.size(); ++r) {
      const BrdfSample& s = table.samples[fold.held[r]];
      if (!at_normal_incidence(s)) {
        predicted[r] = s.value;  // counted exact
        continue;
      }
      any = true;
      Rgb sum{0.0, 0.0, 0.0};
      int n = 0;
      for (std::size_t t : ring_rows) {
        const BrdfSample& q = table.samples[t];
        if (std::abs(q.theta_o - s.theta_o) > tolerance) continue;
        for (int c = 0; c < 3; ++c) sum[c] += std::max(q.value[c], 0.0);
        ++n;
      }
      if (n == 0 || !trained(s.theta_o)) continue;  // a hole
      for (int c = 0; c < 3; ++c) sum[c] /= n;
      predicted[r] = sum;
    }
    add_rows(table, fold.held, predicted, sums);
  }
  if (!any) return std::nullopt;
  return sums.score();
}

}  // namespace brdfmap::bench
