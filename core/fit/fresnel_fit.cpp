// Weighted least squares for (rho_d, R_s) with a candidate grid and continuous refinement.
#include "fit/fresnel_fit.h"

#include <algorithm>
#include <cmath>
#include <vector>

#include "math/conventions.h"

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
  const double h11 = acc.g11 - 2.0 * acc.g12 + acc.g22;
  const double h12 = acc.g12 - acc.g22;
  const double h22 = acc.g22;
  const double s1 = acc.r1() - acc.r2();
  const double s2 = acc.r2();
  const double upper = bounded ? 1.0 : INFINITY;
  auto error = [&](double a, double e) { return acc.error(a, e - a); };
  AmplitudeFit best;
  best.error = INFINITY;
  auto consider = [&](double a, double e) {
    if (!(a >= 0.0) || !(e >= 0.0) || a > upper || e > upper) return;
    const double err = error(a, e);
    if (std::isfinite(err) && err < best.error) best = {a, e - a, err};
  };
  const double bounds[] = {0.0, upper};
  // Both free.
  const double det = h11 * h22 - h12 * h12;
  if (det > 1e-12 * h11 * h22 && det > 0.0) {
    consider((s1 * h22 - s2 * h12) / det, (s2 * h11 - s1 * h12) / det);
  }
  for (double fixed : bounds) {
    if (!std::isfinite(fixed)) continue;
    // a fixed, e free; e fixed, a free.
    if (h22 > 0.0) consider(fixed, std::clamp((s2 - fixed * h12) / h22, 0.0, upper));
    if (h11 > 0.0) consider(std::clamp((s1 - fixed * h12) / h11, 0.0, upper), fixed);
    for (double other : bounds) {
      if (std::isfinite(other)) consider(fixed, other);
    }
  }
  if (!std::isfinite(best.error)) best = {0.0, 0.0, acc.yy()};
  return best;
}

AmplitudeDiffuseFit fit_amplitude_and_diffuse(AmplitudeAccumulator acc, bool bounded, double rho_d_max) {
  // Basis of the residual v ~ x0 + x1 K (1 - q) + x2 K q with x0 = rho_d / pi, x1 = a,
  // x2 = e = a + b; its Gram matrix G and right-hand side r from the accumulated sums.
  const double g11 = acc.g11, g12 = acc.g12, g22 = acc.g22;
  const double G[3][3] = {
      {acc.sum_w(), acc.sum_wk() - acc.sum_wkq(), acc.sum_wkq()},
      {acc.sum_wk() - acc.sum_wkq(), g11 - 2.0 * g12 + g22, g12 - g22},
      {acc.sum_wkq(), g12 - g22, g22}};
  const double r[3] = {acc.sum_wv(), acc.sum_wkv() - acc.sum_wkqv(), acc.sum_wkqv()};
  const double lower[3] = {0.0, 0.0, 0.0};
  const double upper[3] = {std::max(rho_d_max, 0.0) / kPi, bounded ? 1.0 : INFINITY, bounded ? 1.0 : INFINITY};
  auto error = [&](const double x[3]) {
    double e = acc.sum_wvv();
    for (int i = 0; i < 3; ++i) {
      e -= 2.0 * x[i] * r[i];
      for (int j = 0; j < 3; ++j) e += x[i] * G[i][j] * x[j];
    }
    return e;
  };
  double best[3] = {0.0, 0.0, 0.0};
  double best_error = error(best);
  // state 0 = free, 1 = at the lower bound, 2 = at the upper bound.
  for (int code = 0; code < 27; ++code) {
    const int state[3] = {code % 3, (code / 3) % 3, code / 9};
    double x[3] = {0.0, 0.0, 0.0};
    int free_index[3], free_count = 0;
    bool skip = false;
    for (int i = 0; i < 3; ++i) {
      if (state[i] == 0) {
        free_index[free_count++] = i;
      } else {
        x[i] = state[i] == 1 ? lower[i] : upper[i];
        if (!std::isfinite(x[i])) skip = true;
      }
    }
    if (skip) continue;
    if (free_count > 0) {
      // Solve the free block: G_ff x_f = r_f - G_fc x_c (at most 3 x 3, by Gaussian elimination).
      double m[3][4];
      for (int a = 0; a < free_count; ++a) {
        const int i = free_index[a];
        double rhs = r[i];
        for (int j = 0; j < 3; ++j) {
          if (state[j] != 0) rhs -= G[i][j] * x[j];
        }
        for (int b = 0; b < free_count; ++b) m[a][b] = G[i][free_index[b]];
        m[a][free_count] = rhs;
      }
      bool singular = false;
      for (int c = 0; c < free_count && !singular; ++c) {
        int pivot = c;
        for (int a = c + 1; a < free_count; ++a) {
          if (std::fabs(m[a][c]) > std::fabs(m[pivot][c])) pivot = a;
        }
        if (!(std::fabs(m[pivot][c]) > 1e-300)) {
          singular = true;
          break;
        }
        if (pivot != c) {
          for (int b = 0; b <= free_count; ++b) std::swap(m[c][b], m[pivot][b]);
        }
        for (int a = 0; a < free_count; ++a) {
          if (a == c) continue;
          const double f = m[a][c] / m[c][c];
          for (int b = c; b <= free_count; ++b) m[a][b] -= f * m[c][b];
        }
      }
      if (singular) continue;
      for (int a = 0; a < free_count; ++a) {
        const int i = free_index[a];
        x[i] = m[a][free_count] / m[a][a];
        if (!(x[i] >= lower[i]) || x[i] > upper[i]) skip = true;
      }
      if (skip) continue;
    }
    const double e = error(x);
    if (std::isfinite(e) && e < best_error) {
      best_error = e;
      for (int i = 0; i < 3; ++i) best[i] = x[i];
    }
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
  const double g11 = acc.g11, g12 = acc.g12, g22 = acc.g22;
  // The 3 x 3 Gram of the basis (1, K (1 - q), K q) and its right-hand side, as in
  // fit_amplitude_and_diffuse; x = x0_vec + T (x0, a) with x0_vec = (0, 0, r),
  // T = [[1, 0], [0, 1], [0, 1 - r]].
  const double G[3][3] = {
      {acc.sum_w(), acc.sum_wk() - acc.sum_wkq(), acc.sum_wkq()},
      {acc.sum_wk() - acc.sum_wkq(), g11 - 2.0 * g12 + g22, g12 - g22},
      {acc.sum_wkq(), g12 - g22, g22}};
  const double rv[3] = {acc.sum_wv(), acc.sum_wkv() - acc.sum_wkqv(), acc.sum_wkqv()};
  auto error3 = [&](const double x[3]) {
    double e = acc.sum_wvv();
    for (int i = 0; i < 3; ++i) {
      e -= 2.0 * x[i] * rv[i];
      for (int j = 0; j < 3; ++j) e += x[i] * G[i][j] * x[j];
    }
    return e;
  };
  auto full = [&](double x0, double a, double out[3]) {
    out[0] = x0;
    out[1] = a;
    out[2] = r + a * (1.0 - r);
  };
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
      c[p] += T[i][p] * (rv[i] - gx);
    }
  }
  const double lo[2] = {0.0, a_lo}, hi[2] = {std::max(rho_d_max, 0.0) / kPi, a_hi};
  auto consider = [&](double x0, double a) {
    if (!(x0 >= lo[0]) || x0 > hi[0] || !(a >= lo[1]) || a > hi[1]) return;
    double x[3];
    full(x0, a, x);
    const double e = error3(x);
    if (std::isfinite(e) && e < best.amplitude.error) {
      best.amplitude.error = e;
      best.rho_d = x0 * kPi;
      best.amplitude.normal = a;
      best.amplitude.rise = x[2] - a;
    }
  };
  const double det = H[0][0] * H[1][1] - H[0][1] * H[0][1];
  if (det > 1e-14 * std::fabs(H[0][0] * H[1][1]) && det > 0.0) {
    consider((c[0] * H[1][1] - c[1] * H[0][1]) / det, (c[1] * H[0][0] - c[0] * H[0][1]) / det);
  }
  for (double x0 : {lo[0], hi[0]}) {
    if (!std::isfinite(x0)) continue;
    if (H[1][1] > 0.0) consider(x0, std::clamp((c[1] - H[0][1] * x0) / H[1][1], lo[1], hi[1]));
    for (double a : {lo[1], hi[1]}) {
      if (std::isfinite(a)) consider(x0, a);
    }
  }
  for (double a : {lo[1], hi[1]}) {
    if (!std::isfinite(a)) continue;
    if (H[0][0] > 0.0) consider(std::clamp((c[0] - H[0][1] * a) / H[0][0], lo[0], hi[0]), a);
  }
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
  const double golden = 0.5 * (std::sqrt(5.0) - 1.0);
  double lo = std::max(kLow, best_r - step), hi = std::min(kHigh, best_r + step);
  double r1 = hi - golden * (hi - lo), r2 = lo + golden * (hi - lo);
  double f1 = total(r1, nullptr), f2 = total(r2, nullptr);
  for (int iteration = 0; iteration < 60 && hi - lo > 1e-9; ++iteration) {
    if (f1 <= f2) {
      hi = r2;
      r2 = r1;
      f2 = f1;
      r1 = hi - golden * (hi - lo);
      f1 = total(r1, nullptr);
    } else {
      lo = r1;
      r1 = r2;
      f1 = f2;
      r2 = lo + golden * (hi - lo);
      f2 = total(r2, nullptr);
    }
  }
  const double r = f1 <= f2 ? r1 : r2;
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
