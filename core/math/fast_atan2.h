// atan2 without the libm call, for table lookups that need an angle per evaluation (the
// shadowing table's theta and phi of every light direction; the renderer asks for one per
// pixel and light). libm's atan2 is correctly rounded and several times slower; a table index
// only needs the angle to ~1e-9 rad, far below any table's node spacing.
#pragma once

#include <algorithm>
#include <cmath>

#include "math/conventions.h"

namespace brdfmap {

/// atan2(y, x) in [-pi, pi] within 1e-9 rad (0 for x = y = 0; the sign of a zero y is not
/// kept, so atan2(-0, x) gives +0 or +pi). Finite inputs only.
///
/// Why this is accurate: the angle is reduced to t = small / big in [0, 1] and, above
/// tan(pi/8), by atan(t) = pi/4 + atan((t - 1) / (t + 1)) -- computed as (small - big) /
/// (small + big), one division either way -- so |t| <= tan(pi/8) = 0.4142. The alternating
/// Taylor series of atan to t^19 then errs by less than its next term, t^21 / 21 < 5e-10.
inline double fast_atan2(double y, double x) {
  constexpr double kTanPiOver8 = 0.41421356237309504880;
  const double ax = std::fabs(x);
  const double ay = std::fabs(y);
  const double big = std::max(ax, ay);
  const double small = std::min(ax, ay);
  if (!(big > 0.0)) return 0.0;
  double t = 0.0;
  double base = 0.0;
  if (small > kTanPiOver8 * big) {
    t = (small - big) / (small + big);
    base = 0.25 * kPi;
  } else {
    t = small / big;
  }
  const double t2 = t * t;
  // The coefficients (-1)^n / (2n + 1), n = 0 .. 9, in t^2 by Estrin's scheme: pairs, then
  // pairs of pairs, so the dependent chain is 4 multiply-adds deep instead of Horner's 10
  // (the lookup is latency-bound).
  const double t4 = t2 * t2;
  const double t8 = t4 * t4;
  const double p01 = 1.0 - (1.0 / 3.0) * t2;
  const double p23 = 1.0 / 5.0 - (1.0 / 7.0) * t2;
  const double p45 = 1.0 / 9.0 - (1.0 / 11.0) * t2;
  const double p67 = 1.0 / 13.0 - (1.0 / 15.0) * t2;
  const double p89 = 1.0 / 17.0 - (1.0 / 19.0) * t2;
  const double series = (p01 + t4 * p23) + t8 * ((p45 + t4 * p67) + t8 * p89);
  double angle = base + t * series;  // atan(small / big) in [0, pi/4]
  if (ay > ax) angle = kHalfPi - angle;
  if (x < 0.0) angle = kPi - angle;
  return y < 0.0 ? -angle : angle;
}

}  // namespace brdfmap
