// Robust losses: their names (robust_loss.h; the losses and weights are inline there).
#include "fit/robust_loss.h"

#include <cmath>

#include "math/errors.h"

namespace brdfmap {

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
