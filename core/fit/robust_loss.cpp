// Robust losses and their IRLS weights (robust_loss.h).
#include "fit/robust_loss.h"

#include <cmath>

#include "math/errors.h"

namespace brdfmap {

double robust_rho(RobustLoss loss, double residual, double delta) {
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

double robust_weight(RobustLoss loss, double residual, double delta) {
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

const char* to_string(RobustLoss loss) {
  switch (loss) {
    case RobustLoss::squared: return "squared";
    case RobustLoss::soft_l1: return "soft-l1";
    case RobustLoss::huber: return "huber";
    case RobustLoss::cauchy: return "cauchy";
  }
  return "?";
}

RobustLoss parse_robust_loss(const std::string& text) {
  if (text == "squared") return RobustLoss::squared;
  if (text == "soft-l1") return RobustLoss::soft_l1;
  if (text == "huber") return RobustLoss::huber;
  if (text == "cauchy") return RobustLoss::cauchy;
  throw InvalidArgument("robust loss '" + text + "': expected one of squared, soft-l1, huber, cauchy");
}

}  // namespace brdfmap
