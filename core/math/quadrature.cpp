// Hemisphere quadrature graded towards the pole.
#include "math/quadrature.h"

#include <cmath>
#include <string>

#include "math/errors.h"

namespace brdfmap {

std::vector<QuadratureNode> hemisphere_quadrature(int theta_count, int phi_count) {
  if (theta_count < 2 || phi_count < 2) {
    throw InvalidArgument("hemisphere_quadrature: expected at least 2 theta and 2 phi nodes, got " +
                          std::to_string(theta_count) + " x " + std::to_string(phi_count));
  }
  std::vector<QuadratureNode> nodes;
  nodes.reserve(static_cast<std::size_t>(theta_count) * phi_count);
  const double dt = 1.0 / theta_count;
  const double dphi = kTwoPi / phi_count;
  for (int i = 0; i < theta_count; ++i) {
    // theta = (pi/2) t^2: dtheta = pi t dt, so the solid angle of a cell is
    // sin(theta) * pi t dt * dphi at the midpoint t.
    const double t = (i + 0.5) * dt;
    const double theta = kHalfPi * t * t;
    const double ring_weight = std::sin(theta) * kPi * t * dt * dphi;
    for (int j = 0; j < phi_count; ++j) {
      QuadratureNode node;
      node.theta = theta;
      node.phi = (j + 0.5) * dphi;
      node.direction = direction_from_spherical(theta, node.phi);
      node.weight = ring_weight;
      nodes.push_back(node);
    }
  }
  return nodes;
}

}  // namespace brdfmap
