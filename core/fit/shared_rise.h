// One Fresnel rise for every channel in the log-ratio fits (log_ratio_fit.h,
// log_ratio_profile.h). The amplitude of channel c is F_c = a_c + (g_c - a_c) q with
// q = (1 - k1.h)^5. A measurement up to theta_i = 60 deg sees q <= 0.03 at its peaks, so the
// rise g_c - a_c is barely seen at all, and fitted per channel it follows each wavelength's
// noise and the instrument's per-wavelength artifacts (one paint: -0.04 / 0.09 / 0.75), which
// then colours every grazing highlight. A clear coat's or a dielectric's rise is one number
// (Fresnel's reflectance rises alike at every wavelength), so the fits tie it:
//
//   g_c = a_c + b,   b in [-min_c a_c, 1 - max_c a_c]   (0 <= F_c <= 1 at every angle),
//
// a_c stay free per channel (a coloured F0, a metal's, is still drawn). The fits assemble their
// normal equations in the untied parameters (a_c, g_c) and reduce them to the tied ones
// (a_c, b, with b held in g_0's place and g_1, g_2 unused): J_tied = J T with
// T = d(untied) / d(tied), so J_tied^T W J_tied = T^T (J^T W J) T.
#pragma once

#include <Eigen/Core>

namespace brdfmap {

/// Where a_0 and g_0 sit in a fit's parameter vector (a_c = normal + c, g_c = grazing + c).
struct RiseSlots {
  int normal = 0;
  int grazing = 0;
};

/// The normal equations of the untied parameters reduced to the tied ones, in place (the rows
/// and columns of g_1, g_2 become zero: the caller holds them fixed).
void reduce_to_shared_rise(Eigen::MatrixXd& jtj, Eigen::VectorXd& jtr, RiseSlots slots);

/// One iteration's tie at x (tie_shared_rise).
struct SharedRiseTie {
  double rise = 0.0;  ///< b at x
  double lo = 0.0;    ///< b's bounds at x: -min a_c and 1 - max a_c (infinite when unbounded)
  double hi = 0.0;
  /// The slot of the a_k that b follows on an active bound (b = 1 - a_k at the top, b = -a_k at
  /// the bottom: the channel that sets the bound), -1 when b moves on its own. b's own slot is
  /// then no parameter of this iteration: the caller holds it fixed.
  int follows = -1;
  bool top = false;  ///< the bound b follows: the top (1 - a_k) or the bottom (-a_k)
};

/// reduce_to_shared_rise, and an active bound of b folded in. When b sits on a bound and its
/// descent points out of it, b stays on that bound while the channel that sets it moves: the
/// equations are reduced once more, by b = 1 - a_k (or -a_k), so a_k's column becomes
/// J_a_k - J_b. Without it b would be held fixed while a_k stepped past it, and the trial's
/// clamp then pulled b off its optimum (each step undone, Levenberg-Marquardt crawling: a
/// Schlick truth's F(90 deg) = 1 took 10 times the iterations of an untied fit).
SharedRiseTie tie_shared_rise(Eigen::MatrixXd& jtj, Eigen::VectorXd& jtr, const Eigen::VectorXd& x,
                              RiseSlots slots, bool bounded);

/// Writes the tie into a trial point: b = the tie's rise plus b's step, or, when b follows a_k,
/// the bound at the trial's a_k; g_c = a_c + b clamped as impose_shared_rise does.
void impose_tied_step(Eigen::VectorXd& trial, const Eigen::VectorXd& step,
                      const SharedRiseTie& tie, RiseSlots slots, bool bounded);

/// The shared rise b of an untied vector: the mean of g_c - a_c, within its bounds.
double shared_rise_of(const Eigen::VectorXd& x, RiseSlots slots);

/// Writes the tie into `x`: g_c = a_c + b with b clamped into [-min a, 1 - max a] (and into
/// [-min a, inf) when the amplitude is unbounded, `bounded` false).
void impose_shared_rise(Eigen::VectorXd& x, double b, RiseSlots slots, bool bounded);

/// One amplitude for every channel (`--rise neutral`): a_c = a_0 and g_c = g_0, a dielectric's
/// uncoloured highlight (a clear coat's or a plastic's Fresnel reflectance is the same at every
/// visible wavelength to a few per cent; the colour is the body's). The normal equations reduced
/// to (a_0, g_0), in place: a_1, a_2, g_1 and g_2 move with them, their rows and columns become
/// zero and the caller holds them fixed. a_0 and g_0 keep their box [0, 1] (bounded) as they are.
void reduce_to_neutral_amplitude(Eigen::MatrixXd& jtj, Eigen::VectorXd& jtr, RiseSlots slots);

/// Writes the tie into `x`: a_c = a_0 and g_c = g_0.
void impose_neutral_amplitude(Eigen::VectorXd& x, RiseSlots slots);

/// A start for the tie: a_0 and g_0 the means over the channels, then imposed.
void start_neutral_amplitude(Eigen::VectorXd& x, RiseSlots slots);

/// The bounds of b at `x`'s a_c.
void shared_rise_bounds(const Eigen::VectorXd& x, RiseSlots slots, bool bounded, double& lo, double& hi);

}  // namespace brdfmap
