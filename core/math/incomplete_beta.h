// The incomplete beta function, for the closed-form shadowing of a Student-t slope
// distribution (model/shadowing_table.h): the tail mass of its 1-D marginal is
// B(x; nu, 1/2) / 2 with x = 1 / (1 + c^2).
#pragma once

namespace brdfmap {

/// log B(a, b) = log Gamma(a) + log Gamma(b) - log Gamma(a + b), a, b > 0.
double log_beta(double a, double b);

/// The regularised incomplete beta function I_x(a, b) = B(x; a, b) / B(a, b) for a, b > 0 and
/// x in [0, 1] (clamped), by its continued fraction (modified Lentz), evaluated on the side of
/// the mean where it converges fast and mirrored by I_x(a, b) = 1 - I_{1-x}(b, a) otherwise.
/// Relative accuracy ~1e-14; throws InvalidArgument for a, b <= 0 or a non-finite argument.
double regularized_incomplete_beta(double a, double b, double x);

}  // namespace brdfmap
