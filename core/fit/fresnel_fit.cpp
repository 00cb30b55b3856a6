// Weighted least squares for (rho_d, R_s) with a candidate grid and continuous refinement.
#include "fit/fresnel_fit.h"

#include <algorithm>
#include <cmath>
#include <vector>

#include "math/box_least_squares.h"
#include "math/conventions.h"
#include "math/golden_section.h"

namespace brdfmap {

namespace {

// Why 10: see the file comment (R_s above 1 only for scaled data; beyond 10 it is a failure
// of the lobe shape, not a reflectance).
constexpr double kMaxRs = 10.0;

std::vector<double> candidates(FresnelRange range) {
  std::vector<double> out;
  if (range != FresnelRange::metal) {
    for (int i = 0; i <= 18; ++i) out.push_back(0.02 + 0.01 * i);  // 0.02 .. 0.20
  }
  if (range != FresnelRange::dielectric) {
    for (int i = 0; i <= 8; ++i) out.push_back(0.5 + 0.05 * i);  // 0.50 .. 0.90
  }
  return out;
}

bool in_range(FresnelRange range, double r_s) {
  const bool dielectric = r_s >= 0.02 - 1e-12 && r_s <= 0.2 + 1e-12;
  const bool metal = r_s >= 0.5 - 1e-12 && r_s <= 0.9 + 1e-12;
  if (range == FresnelRange::metal) return metal;
  if (range == FresnelRange::dielectric) return dielectric;
  return metal || dielectric;
}

}  // namespace

void FresnelAccumulator::add(double value, double lobe, double schlick_term, double weight) {
  if (!std::isfinite(value) || !std::isfinite(lobe) || !(weight > 0.0)) return;
  // y = f - K s5 is explained by b1 = 1/pi (times rho_d) and b2 = K (1 - s5) (times R_s).
  const double y = value - lobe * schlick_term;
  const double b1 = 1.0 / kPi;
  const double b2 = lobe * (1.0 - schlick_term);
  s11 += weight * b1 * b1;
  s12 += weight * b1 * b2;
  s22 += weight * b2 * b2;
  s1y += weight * b1 * y;
  s2y += weight * b2 * y;
  syy += weight * y * y;
  ++count_;
}

double FresnelAccumulator::error(double rho_d, double r_s) const {
  return syy - 2.0 * (rho_d * s1y + r_s * s2y) + rho_d * rho_d * s11 + 2.0 * rho_d * r_s * s12 +
         r_s * r_s * s22;
}

FresnelFit fit_fresnel_and_diffuse(const FresnelAccumulator& acc, FresnelRange range,
                                   bool fit_diffuse, double fixed_rho_d) {
  auto best_rho_d = [&](double r_s) {
    if (!fit_diffuse || !(acc.s11 > 0.0)) return fixed_rho_d;
    return std::max(0.0, (acc.s1y - r_s * acc.s12) / acc.s11);
  };
  auto best_r_s = [&](double rho_d) {
    if (!(acc.s22 > 0.0)) return 0.04;
    return std::clamp((acc.s2y - rho_d * acc.s12) / acc.s22, 0.0, kMaxRs);
  };
  FresnelFit fit;
  fit.error = INFINITY;
  for (double r_s : candidates(range)) {
    const double rho_d = best_rho_d(r_s);
    const double e = acc.error(rho_d, r_s);
    if (e < fit.error) fit = {r_s, rho_d, e, false};
  }
  // Continuous refinement: the joint optimum, or alternating constrained 1-D optima (a few
  // rounds converge because the problem is a convex quadratic on a box).
  double r_s = fit.r_s;
  double rho_d = fit.rho_d;
  for (int round = 0; round < 50; ++round) {
    r_s = best_r_s(rho_d);
    rho_d = best_rho_d(r_s);
  }
  const double e = acc.error(rho_d, r_s);
  if (std::isfinite(e) && e <= fit.error) {
    fit.r_s = r_s;
    fit.rho_d = rho_d;
    fit.error = e;
    fit.left_range = !in_range(range, r_s);
  }
  return fit;
}

void AmplitudeAccumulator::add(double value, double lobe, double schlick_term, double weight) {
  if (!std::isfinite(value) || !std::isfinite(lobe) || !(weight > 0.0)) return;
  const double b1 = lobe;
  const double b2 = lobe * schlick_term;
  g11 += weight * b1 * b1;
  g12 += weight * b1 * b2;
  g22 += weight * b2 * b2;
  kv_ += weight * b1 * value;
  kqv_ += weight * b2 * value;
  vv_ += weight * value * value;
  w_ += weight;
  k_ += weight * b1;
  kq_ += weight * b2;
  v_ += weight * value;
  ++count_;
}

AmplitudeAccumulator AmplitudeAccumulator::from_sums(double wkk, double wkkq, double wkkqq, double wkv,
                                                     double wkqv, double wvv, double w, double wk,
                                                     double wkq, double wv, std::size_t count) {
  AmplitudeAccumulator acc;
  acc.g11 = wkk;
  acc.g12 = wkkq;
  acc.g22 = wkkqq;
  acc.kv_ = wkv;
  acc.kqv_ = wkqv;
  acc.vv_ = wvv;
  acc.w_ = w;
  acc.k_ = wk;
  acc.kq_ = wkq;
  acc.v_ = wv;
  acc.count_ = count;
  return acc;
}

void AmplitudeAccumulator::set_rho_d(double rho_d) { rho_d_ = rho_d; }

double AmplitudeAccumulator::error(double a, double b) const {
  return yy() - 2.0 * (a * r1() + b * r2()) + a * a * g11 + 2.0 * a * b * g12 + b * b * g22;
}

AmplitudeFit fit_amplitude(const AmplitudeAccumulator& acc, bool bounded) {
  // In the variables (a, e), e = a + b = F at grazing, F = a (1 - q) + e q with q = (1 - c)^5:
  // F >= 0 at every angle exactly when a >= 0 and e >= 0 (F is linear in q on [0, 1]), and
  // F <= 1 exactly when a, e <= 1. A box, so the minimum is among the 3 x 3 choices of each
  // variable free, at its lower or at its upper bound.
  BoxQuadratic q;
  q.n = 2;
  q.a[0][0] = acc.g11 - 2.0 * acc.g12 + acc.g22;
  q.a[0][1] = q.a[1][0] = acc.g12 - acc.g22;
  q.a[1][1] = acc.g22;
  q.b = {acc.r1() - acc.r2(), acc.r2(), 0.0};
  const double upper = bounded ? 1.0 : INFINITY;
  q.lo = {0.0, 0.0, 0.0};
  q.hi = {upper, upper, 0.0};
  const BoxMinimum m = minimize_box_quadratic(q, [&](const BoxPoint& x) { return acc.error(x[0], x[1] - x[0]); });
  if (!m.found) return {0.0, 0.0, acc.yy()};
  return {m.x[0], m.x[1] - m.x[0], m.value};
}

namespace {

/// The 3 x 3 Gram matrix G of the basis (1, K (1 - q), K q) of the residual and its right-hand
/// side r, from the accumulated sums: the error of coefficients x is vv - 2 x.r + x^T G x.
struct DiffuseAmplitudeNormal {
  double G[3][3];
  double r[3];
  double vv;

  explicit DiffuseAmplitudeNormal(const AmplitudeAccumulator& acc)
      : G{{acc.sum_w(), acc.sum_wk() - acc.sum_wkq(), acc.sum_wkq()},
          {acc.sum_wk() - acc.sum_wkq(), acc.g11 - 2.0 * acc.g12 + acc.g22, acc.g12 - acc.g22},
          {acc.sum_wkq(), acc.g12 - acc.g22, acc.g22}},
        r{acc.sum_wv(), acc.sum_wkv() - acc.sum_wkqv(), acc.sum_wkqv()},
        vv(acc.sum_wvv()) {}

  double error(const BoxPoint& x) const {
    double e = vv;
    for (int i = 0; i < 3; ++i) {
      e -= 2.0 * x[i] * r[i];
      for (int j = 0; j < 3; ++j) e += x[i] * G[i][j] * x[j];
    }
    return e;
  }
};

}  // namespace

AmplitudeDiffuseFit fit_amplitude_and_diffuse(AmplitudeAccumulator acc, bool bounded, double rho_d_max) {
  // Basis of the residual v ~ x0 + x1 K (1 - q) + x2 K q with x0 = rho_d / pi, x1 = a,
  // x2 = e = a + b: a box (fit_amplitude), with x0 in [0, rho_d_max / pi].
  const DiffuseAmplitudeNormal normal(acc);
  BoxQuadratic q;
  q.n = 3;
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) q.a[i][j] = normal.G[i][j];
    q.b[i] = normal.r[i];
  }
  q.lo = {0.0, 0.0, 0.0};
  q.hi = {std::max(rho_d_max, 0.0) / kPi, bounded ? 1.0 : INFINITY, bounded ? 1.0 : INFINITY};
  BoxPoint best{0.0, 0.0, 0.0};
  double best_error = normal.error(best);
  const BoxMinimum m = minimize_box_quadratic(q, [&](const BoxPoint& x) { return normal.error(x); });
  if (m.found && m.value < best_error) {
    best = m.x;
    best_error = m.value;
  }
  AmplitudeDiffuseFit out;
  out.rho_d = best[0] * kPi;
  out.amplitude.normal = best[1];
  out.amplitude.rise = best[2] - best[1];
  out.amplitude.error = best_error;
  return out;
}

namespace {

// One channel with the rise tied: e = a + b = r + a (1 - r). In (x0 = rho_d / pi, a) the model
// is x0 + a K (1 - r q) + r K q: two free variables, a box, solved by trying each variable free
// or at a bound (a's upper bound also keeps e <= 1 when bounded).
AmplitudeDiffuseFit fit_tied_channel(const AmplitudeAccumulator& acc, double r, bool bounded, double rho_d_max) {
  // The 3 x 3 normal equations of fit_amplitude_and_diffuse; x = x0_vec + T (x0, a) with
  // x0_vec = (0, 0, r), T = [[1, 0], [0, 1], [0, 1 - r]].
  const DiffuseAmplitudeNormal normal(acc);
  const double(&G)[3][3] = normal.G;
  auto full = [&](double x0, double a) { return BoxPoint{x0, a, r + a * (1.0 - r)}; };
  // Bounds on a: F >= 0 needs a >= 0 and e >= 0; F <= 1 (bounded) needs a <= 1 and e <= 1.
  double a_lo = 0.0, a_hi = bounded ? 1.0 : INFINITY;
  const double slope = 1.0 - r;  // e = r + a slope
  if (slope > 0.0) {
    a_lo = std::max(a_lo, -r / slope);
    if (bounded) a_hi = std::min(a_hi, (1.0 - r) / slope);
  } else if (slope < 0.0) {
    a_hi = std::min(a_hi, -r / slope);
    if (bounded) a_lo = std::max(a_lo, (1.0 - r) / slope);
  } else if (r < 0.0 || (bounded && r > 1.0)) {
    a_hi = -1.0;  // e = r for every a: infeasible
  }
  AmplitudeDiffuseFit best;
  best.amplitude.error = INFINITY;
  if (!(a_lo <= a_hi)) return best;
  // Reduced 2 x 2 problem: H z = c, z = (x0, a).
  const double T[3][2] = {{1.0, 0.0}, {0.0, 1.0}, {0.0, 1.0 - r}};
  const double base[3] = {0.0, 0.0, r};
  double H[2][2] = {{0, 0}, {0, 0}}, c[2] = {0, 0};
  for (int p = 0; p < 2; ++p) {
    for (int q = 0; q < 2; ++q) {
      for (int i = 0; i < 3; ++i) {
        for (int j = 0; j < 3; ++j) H[p][q] += T[i][p] * G[i][j] * T[j][q];
      }
    }
    for (int i = 0; i < 3; ++i) {
      double gx = 0.0;
      for (int j = 0; j < 3; ++j) gx += G[i][j] * base[j];
      c[p] += T[i][p] * (normal.r[i] - gx);
    }
  }
  BoxQuadratic reduced;
  reduced.n = 2;
  reduced.a[0][0] = H[0][0];
  // H is symmetric up to the rounding of its two sums; one of them serves both triangles.
  reduced.a[0][1] = reduced.a[1][0] = H[0][1];
  reduced.a[1][1] = H[1][1];
  reduced.b = {c[0], c[1], 0.0};
  reduced.lo = {0.0, a_lo, 0.0};
  reduced.hi = {std::max(rho_d_max, 0.0) / kPi, a_hi, 0.0};
  const BoxMinimum m =
      minimize_box_quadratic(reduced, [&](const BoxPoint& z) { return normal.error(full(z[0], z[1])); });
  if (!m.found) return best;
  const BoxPoint x = full(m.x[0], m.x[1]);
  best.amplitude.error = m.value;
  best.rho_d = x[0] * kPi;
  best.amplitude.normal = x[1];
  best.amplitude.rise = x[2] - x[1];
  return best;
}

}  // namespace

SharedRiseFit fit_shared_rise_at(const std::array<AmplitudeAccumulator, 3>& acc, const std::vector<int>& channels,
                                 bool bounded, const Rgb& rho_d_max, double ratio) {
  SharedRiseFit out;
  out.ratio = ratio;
  for (int c : channels) {
    out.channels[c] = fit_tied_channel(acc[c], ratio, bounded, rho_d_max[c]);
    out.error += out.channels[c].amplitude.error;
  }
  out.valid = std::isfinite(out.error);
  return out;
}

SharedRiseFit fit_shared_rise(const std::array<AmplitudeAccumulator, 3>& acc, const std::vector<int>& channels,
                              bool bounded, const Rgb& rho_d_max) {
  auto total = [&](double r, std::array<AmplitudeDiffuseFit, 3>* out) {
    double sum = 0.0;
    for (int c : channels) {
      const AmplitudeDiffuseFit fit = fit_tied_channel(acc[c], r, bounded, rho_d_max[c]);
      sum += fit.amplitude.error;
      if (out) (*out)[c] = fit;
    }
    return sum;
  };
  constexpr double kLow = -1.0, kHigh = 2.0;
  constexpr int kGrid = 31;
  double best_r = 0.0, best = INFINITY;
  for (int i = 0; i < kGrid; ++i) {
    const double r = kLow + (kHigh - kLow) * i / (kGrid - 1);
    const double e = total(r, nullptr);
    if (e < best) {
      best = e;
      best_r = r;
    }
  }
  const double step = (kHigh - kLow) / (kGrid - 1);
  GoldenSectionOptions golden;
  golden.max_iterations = 60;
  golden.x_tolerance = 1e-9;
  const double r = minimize_golden_section([&](double x) { return total(x, nullptr); },
                                           std::max(kLow, best_r - step), std::min(kHigh, best_r + step), golden)
                       .x;
  SharedRiseFit out;
  const double e = total(r, &out.channels);
  if (e <= best) {
    out.ratio = r;
    out.error = e;
  } else {
    out.ratio = best_r;
    out.error = total(best_r, &out.channels);
  }
  out.valid = std::isfinite(out.error);
  return out;
}

}  // namespace brdfmap
