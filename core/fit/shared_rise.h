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

/// The shared rise b of an untied vector: the mean of g_c - a_c, within its bounds.
double shared_rise_of(const Eigen::VectorXd& x, RiseSlots slots);

/// Writes the tie into `x`: g_c = a_c + b with b clamped into [-min a, 1 - max a] (and into
/// [-min a, inf) when the amplitude is unbounded, `bounded` false).
void impose_shared_rise(Eigen::VectorXd& x, double b, RiseSlots slots, bool bounded);

/// The bounds of b at `x`'s a_c.
void shared_rise_bounds(const Eigen::VectorXd& x, RiseSlots slots, bool bounded, double& lo, double& hi);

}  // namespace brdfmap
