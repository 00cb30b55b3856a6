// direction_from_spherical for a table's incident directions, read sample by sample. Tables list
// the outgoing directions of one incidence together (a UTIA table: 288 in a row), so the sine and
// cosine of the incidence angles are computed once per run of the same angles (bit for bit the
// same angles: the direction is then exactly the one computed per sample).
#pragma once

#include <cmath>
#include <cstring>

#include "math/conventions.h"

namespace brdfmap {

class IncidenceDirection {
 public:
  /// direction_from_spherical(theta, phi), and cos(theta) below, for this sample's angles.
  const Vec3& at(double theta, double phi) {
    if (!valid_ || !same_bits(theta, theta_) || !same_bits(phi, phi_)) {
      valid_ = true;
      theta_ = theta;
      phi_ = phi;
      direction_ = direction_from_spherical(theta, phi);
      cos_theta_ = std::cos(theta);
    }
    return direction_;
  }
  /// std::cos(theta) of the last at().
  double cos_theta() const { return cos_theta_; }

 private:
  static bool same_bits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }

  bool valid_ = false;
  double theta_ = 0.0, phi_ = 0.0;
  Vec3 direction_{};
  double cos_theta_ = 1.0;
};

}  // namespace brdfmap
