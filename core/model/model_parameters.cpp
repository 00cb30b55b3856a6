// The specular amplitude of the fitted parameters.
#include "model/model_parameters.h"

#include <algorithm>

namespace brdfmap {

double FitParameters::amplitude(int channel, double cos_d) const {
  // Clamp: rounding can put k.h a hair outside [0, 1]; (1 - c)^5 must stay in [0, 1].
  const double m = 1.0 - std::clamp(cos_d, 0.0, 1.0);
  const double m2 = m * m;
  return fresnel_r0[channel] + fresnel_rise[channel] * m2 * m2 * m;
}

}  // namespace brdfmap
