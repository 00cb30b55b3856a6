#include "suite/scoring.h"

#include <cmath>
#include <thread>

namespace brdfmap::bench {
namespace {

double log_term(double value, double cos_theta_i) {
  // Why: a reconstruction may dip slightly below zero; keep log's argument positive.
  return std::log(std::max(1.0 + value * cos_theta_i, 1e-12));
}

struct Sums {
  double numerator[2] = {0, 0}, denominator[2] = {0, 0}, log_sum[2] = {0, 0};
  long count[2] = {0, 0};
  long holes = 0;
};

}  // namespace

TruthValues evaluate_truth(const BrdfFunction& truth, const std::vector<DirectionPair>& directions,
                           double missing_theta_deg) {
  TruthValues out;
  out.directions = directions;
  const double cutoff = degrees_to_radians(missing_theta_deg) + 1e-9;
  for (const DirectionPair& d : directions) {
    const Vec3 k1 = direction_from_spherical(d.theta_i, d.phi_i);
    const Vec3 k2 = direction_from_spherical(d.theta_o, d.phi_o);
    out.k1.push_back(k1);
    out.k2.push_back(k2);
    out.value.push_back(truth.evaluate(k1, k2).value_or(Rgb{0.0, 0.0, 0.0}));
    out.missing_region.push_back(std::max(d.theta_i, d.theta_o) > cutoff);
  }
  return out;
}

Score score_model(const BrdfFunction& model, const TruthValues& truth, int threads) {
  threads = std::max(1, threads);
  std::vector<Sums> partial(static_cast<std::size_t>(threads));
  auto work = [&](int t) {
    Sums& s = partial[static_cast<std::size_t>(t)];
    for (std::size_t i = static_cast<std::size_t>(t); i < truth.value.size();
         i += static_cast<std::size_t>(threads)) {
      const std::optional<Rgb> estimate = model.evaluate(truth.k1[i], truth.k2[i]);
      if (!estimate) ++s.holes;
      const Rgb f_hat = estimate.value_or(Rgb{0.0, 0.0, 0.0});
      const int r = truth.missing_region[i] ? 1 : 0;
      const double c = truth.k1[i].z;
      for (int ch = 0; ch < 3; ++ch) {
        const double f = truth.value[i][ch];
        s.numerator[r] += (f_hat[ch] - f) * (f_hat[ch] - f) * c * c;
        s.denominator[r] += f * f * c * c;
        const double dl = log_term(f_hat[ch], c) - log_term(f, c);
        s.log_sum[r] += dl * dl;
        ++s.count[r];
      }
    }
  };
  std::vector<std::thread> pool;
  for (int t = 1; t < threads; ++t) pool.emplace_back(work, t);
  work(0);
  for (std::thread& th : pool) th.join();
  Sums total;
  for (const Sums& s : partial) {
    for (int r = 0; r < 2; ++r) {
      total.numerator[r] += s.numerator[r];
      total.denominator[r] += s.denominator[r];
      total.log_sum[r] += s.log_sum[r];
      total.count[r] += s.count[r];
    }
    total.holes += s.holes;
  }
  auto rel = [&](int r) {
    return total.denominator[r] > 0 ? std::sqrt(total.numerator[r] / total.denominator[r]) : 0.0;
  };
  auto lg = [&](int r) {
    return total.count[r] > 0 ? std::sqrt(total.log_sum[r] / total.count[r]) : 0.0;
  };
  Score score;
  score.observed_relative_rms = rel(0);
  score.missing_relative_rms = rel(1);
  score.observed_log_rms = lg(0);
  score.missing_log_rms = lg(1);
  score.holes = total.holes;
  return score;
}

}  // namespace brdfmap::bench
