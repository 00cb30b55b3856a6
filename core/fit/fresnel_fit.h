// R_s (Schlick, eq. 3) and rho_d per channel by weighted least squares, given the lobe shape.
//
// With the density fixed, every observed value is linear in (rho_d, R_s):
//   f = rho_d / pi + K (1 - c)^5 + R_s K (1 - (1 - c)^5),   K = p <h.n> / (4 g(k1) g(k2)).
// Step 3 of the paper's outer loop picks R_s from a grid of candidates (metals 0.5-0.9,
// dielectrics 0.02-0.2, or both for `auto`); here each candidate is scored by the weighted
// squared error with rho_d re-solved for it, then the unconstrained optimum refines it
// continuously. R_s may leave the candidate ranges when that lowers the error (the result says
// so); it is kept in [0, 10] (above 1 only for data brighter than a perfect mirror allows, e.g.
// a scaled table) and rho_d >= 0.
#pragma once

#include <array>
#include <vector>

#include "fit/fit_options.h"
#include "math/conventions.h"

namespace brdfmap {

/// Accumulated weighted normal equations of the linear model above, for one channel.
class FresnelAccumulator {
 public:
  /// Adds one sample: measured value f, lobe factor K, Schlick term (1 - c)^5, weight.
  void add(double value, double lobe, double schlick_term, double weight);
  std::size_t count() const { return count_; }

  /// Weighted squared error of (rho_d, r_s).
  double error(double rho_d, double r_s) const;

  double s11 = 0, s12 = 0, s22 = 0, s1y = 0, s2y = 0, syy = 0;

 private:
  std::size_t count_ = 0;
};

/// Result of fit_fresnel_and_diffuse.
struct FresnelFit {
  double r_s = 0.04;
  double rho_d = 0.0;
  double error = 0.0;
  bool left_range = false;  ///< the continuous refinement left the candidate range(s)
};

/// Best (rho_d, R_s) for one channel; `fit_diffuse` false keeps rho_d = fixed_rho_d.
FresnelFit fit_fresnel_and_diffuse(const FresnelAccumulator& acc, FresnelRange range,
                                   bool fit_diffuse, double fixed_rho_d);

/// The free specular amplitude (AmplitudeMode free / bounded): with rho_d and the lobe shape
/// fixed, the specular residual y = f - rho_d / pi of every sample is linear in (a, b):
///   y = a K + b K q,   q = (1 - c)^n,   K = p <h.n> / (4 g(k1) g(k2)),  c = k1.h
/// (n = 5, Schlick's rise, or 1: FitParameters::fresnel_exponent; the caller passes q).
/// Since p is scale invariant, a and b carry the lobe's whole magnitude and its rise towards
/// grazing; Schlick's form ties them (b = 1 - a), which forces a Fresnel rise on lobes that have
/// none and caps the magnitude at a mirror's (issue 10). Weighted normal equations per channel.
class AmplitudeAccumulator {
 public:
  /// Adds one sample: measured value f, lobe factor K, rise term q = (1 - c)^n, weight.
  void add(double value, double lobe, double schlick_term, double weight);
  /// An accumulator holding given sums (over samples of weight w, value v, lobe K, Schlick term
  /// q): w K^2, w K^2 q, w K^2 q^2, w K v, w K q v, w v^2, w, w K, w K q, w v, and their count.
  static AmplitudeAccumulator from_sums(double wkk, double wkkq, double wkkqq, double wkv, double wkqv,
                                        double wvv, double w, double wk, double wkq, double wv,
                                        std::size_t count);
  /// Sets the diffuse albedo the residual y = f - rho_d / pi is taken against (default 0).
  void set_rho_d(double rho_d);
  /// Weighted squared error of (a, b) at the current rho_d.
  double error(double a, double b) const;
  std::size_t count() const { return count_; }

  // Normal equations in (a, b): the Gram matrix, and the right-hand side and the residual's
  // squared norm at the current rho_d (derived from the sums below).
  double g11 = 0, g12 = 0, g22 = 0;
  double r1() const { return kv_ - rho_d_ / kPi * k_; }
  double r2() const { return kqv_ - rho_d_ / kPi * kq_; }
  double sum_w() const { return w_; }
  double sum_wk() const { return k_; }
  double sum_wkq() const { return kq_; }
  double sum_wv() const { return v_; }
  double sum_wkv() const { return kv_; }
  double sum_wkqv() const { return kqv_; }
  double sum_wvv() const { return vv_; }
  double yy() const {
    const double d = rho_d_ / kPi;
    return vv_ - 2.0 * d * v_ + d * d * w_;
  }

 private:
  double rho_d_ = 0.0;
  // Sums over the samples (weight w, value v, lobe K, Schlick term q): w K v, w K q v, w v^2,
  // w, w K, w K q, w v.
  double kv_ = 0, kqv_ = 0, vv_ = 0, w_ = 0, k_ = 0, kq_ = 0, v_ = 0;
  std::size_t count_ = 0;
};

/// Result of fit_amplitude.
struct AmplitudeFit {
  double normal = 0.0;   ///< a: F at normal incidence (c = 1)
  double rise = 0.0;     ///< b: F(grazing) - F(normal), >= -a
  double error = 0.0;
};

/// Least squares for (a, b) with F >= 0 at every angle (a >= 0 and a + b >= 0: b may be negative,
/// a lobe that dims towards grazing, as a sheen's normalisation makes it); with `bounded` also
/// F <= 1 (a <= 1 and a + b <= 1). Exact: in (a, a + b) the constraints are a box, and the
/// minimum of the convex quadratic is among the optima with each variable free or at a bound.
AmplitudeFit fit_amplitude(const AmplitudeAccumulator& acc, bool bounded);

/// Result of fit_amplitude_and_diffuse.
struct AmplitudeDiffuseFit {
  AmplitudeFit amplitude;
  double rho_d = 0.0;
};

/// (rho_d, a, b) jointly by least squares: rho_d in [0, rho_d_max], (a, b) constrained as in
/// fit_amplitude. Exact: in (rho_d, a, a + b) the constraints are a box, and the minimum of the
/// convex quadratic is among the 27 choices of each variable free or at one of its bounds.
AmplitudeDiffuseFit fit_amplitude_and_diffuse(AmplitudeAccumulator acc, bool bounded, double rho_d_max);

/// Result of fit_shared_rise.
struct SharedRiseFit {
  double ratio = 0.0;                ///< r: b_c = r (1 - a_c) in every channel
  std::array<AmplitudeDiffuseFit, 3> channels{};
  double error = 0.0;                ///< summed over the channels
  bool valid = false;
};

/// (rho_d,c, a_c) per channel with the rise tied across channels, b_c = r (1 - a_c), one r:
/// Schlick's form (r = 1) scaled, which a dielectric, a Schlick metal, a lobe without Fresnel
/// rise (r = 0) and a sheen that dims towards grazing (r < 0) all have. Four numbers where the
/// free amplitude has six: the rise is the weakest-determined one when no sample is near grazing
/// (a goniometer's few incidences), and sharing it divides its noise between the channels. For
/// each r the channels are exact box-constrained least squares (F >= 0, and <= 1 when
/// `bounded`); r is searched on [-1, 2] (a grid, then golden section). `channels` lists which
/// accumulators take part (the others are left zero).
SharedRiseFit fit_shared_rise(const std::array<AmplitudeAccumulator, 3>& acc, const std::vector<int>& channels,
                              bool bounded, const Rgb& rho_d_max);

/// The same with r given (r = 1: Schlick's form, b_c = 1 - a_c, with a_c and rho_d,c free).
SharedRiseFit fit_shared_rise_at(const std::array<AmplitudeAccumulator, 3>& acc, const std::vector<int>& channels,
                                 bool bounded, const Rgb& rho_d_max, double ratio);



}  // namespace brdfmap
