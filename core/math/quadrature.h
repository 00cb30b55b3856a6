// Quadrature over the hemisphere of half vectors, for the integrals of eq. 2 and eq. 4.
// Nodes are graded towards the pole (theta = (pi/2) t^2 with t uniform) because microfacet
// densities are sharpest around the normal; phi is uniform. Leaf math.
#pragma once

#include <vector>

#include "math/conventions.h"

namespace brdfmap {

/// One quadrature node: a unit direction on the upper hemisphere and its solid-angle weight.
struct QuadratureNode {
  Vec3 direction;
  double theta = 0.0;
  double phi = 0.0;
  double weight = 0.0;  ///< steradians; the weights of a rule sum to 2 pi
};

/// Midpoint rule on the upper hemisphere: theta_count rings (graded towards the pole) by
/// phi_count azimuths. Throws InvalidArgument for counts < 2.
std::vector<QuadratureNode> hemisphere_quadrature(int theta_count, int phi_count);

}  // namespace brdfmap
