// One observed sample as the fitter uses it (fitter.cpp): the directions, half vector and
// everything else that does not change across outer iterations. The GGX refinement
// (ggx_refinement.h) reads the same records, so a large table is not copied for it.
#pragma once

#include "math/conventions.h"

namespace brdfmap {

struct PreparedSample {
  Vec3 k1, k2, h;             ///< unit directions to the light and the viewer; h their half vector
  double theta_i = 0.0, phi_i = 0.0, theta_o = 0.0, phi_o = 0.0;
  double cos_d = 1.0;         ///< k1.h
  double weight = 0.0;        ///< cos^2 theta_i: the weighting of the accuracy metric (docs/method.md section 5)
  double value_factor = 1.0;  ///< p -> value stored on the grid of d
  Rgb value{};
  int cell = -1;              ///< cell of d (observed_distribution.h), -1 before binning
};

}  // namespace brdfmap
