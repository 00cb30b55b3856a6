// Robust losses for the log-ratio residuals of real measurements (real_data_refinement.h).
// A measured table has samples no smooth reflectance model should follow: detector dropouts,
// a wavelength column that stays bright at grazing while its neighbours fall (the instrument's
// own artifact), a sample tilt. Least squares lets each of them pull the fit as the square of its
// residual; a robust loss rho(r) grows like r^2 near 0 and more slowly beyond the scale delta,
// so such samples lose their pull. Minimised by iteratively reweighted least squares: each
// sample's squared residual is weighted by w(r) = rho'(r) / r (Triggs et al. 2000), which for
//
//   soft-l1:  rho = 2 delta^2 (sqrt(1 + (r/delta)^2) - 1),   w = 1 / sqrt(1 + (r/delta)^2)
//   huber:    rho = r^2 (|r| <= delta), 2 delta |r| - delta^2, w = min(1, delta / |r|)
//   cauchy:   rho = delta^2 log(1 + (r/delta)^2),           w = 1 / (1 + (r/delta)^2)
//   squared:  rho = r^2,                                      w = 1
//
// (all normalised so that rho ~ r^2 for |r| << delta).
#pragma once

#include <cmath>
#include <string>

namespace brdfmap {

enum class RobustLoss { squared, soft_l1, huber, cauchy };

/// rho(r) of the loss with scale delta > 0 (see above). Inline: the log-ratio fits call it for
/// every value of every trial.
inline double robust_rho(RobustLoss loss, double residual, double delta) {
  const double z = (residual / delta) * (residual / delta);
  switch (loss) {
    case RobustLoss::squared: return residual * residual;
    case RobustLoss::soft_l1: return 2.0 * delta * delta * (std::sqrt(1.0 + z) - 1.0);
    case RobustLoss::huber: {
      const double a = std::abs(residual);
      return a <= delta ? residual * residual : 2.0 * delta * a - delta * delta;
    }
    case RobustLoss::cauchy: return delta * delta * std::log1p(z);
  }
  return residual * residual;
}

/// The IRLS weight w(r) = rho'(r) / (2 r), in (0, 1]; 1 at r = 0. Inline like robust_rho.
inline double robust_weight(RobustLoss loss, double residual, double delta) {
  const double z = (residual / delta) * (residual / delta);
  switch (loss) {
    case RobustLoss::squared: return 1.0;
    case RobustLoss::soft_l1: return 1.0 / std::sqrt(1.0 + z);
    case RobustLoss::huber: {
      const double a = std::abs(residual);
      return a <= delta ? 1.0 : delta / a;
    }
    case RobustLoss::cauchy: return 1.0 / (1.0 + z);
  }
  return 1.0;
}

/// A sample counts as down-weighted when its weight falls below this: for soft-l1 beyond
/// |r| = sqrt(3) delta, for cauchy beyond delta, for huber beyond 2 delta.
inline constexpr double kDownWeighted = 0.5;

const char* to_string(RobustLoss loss);  ///< "squared", "soft-l1", "huber", "cauchy"
/// Parses the names of to_string; throws InvalidArgument listing them.
RobustLoss parse_robust_loss(const std::string& text);

}  // namespace brdfmap
