#include "export/rgl_round_trip.h"

#include <algorithm>
#include <cmath>

#include "math/errors.h"

namespace brdfmap {

Vec3 uniform_hemisphere_direction(std::mt19937& rng) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const double z = u(rng), phi = kTwoPi * u(rng);
  const double r = std::sqrt(std::max(0.0, 1.0 - z * z));
  return {r * std::cos(phi), r * std::sin(phi), z};
}

RglRoundTrip rgl_round_trip(const RglMaterial& file, const BrdfFunction& brdf, int pairs,
                            double theta_max_deg, unsigned seed) {
  if (pairs < 1 || !(theta_max_deg > 1.0 && theta_max_deg <= 90.0)) {
    throw InvalidArgument("RGL round trip: pairs >= 1 and theta_max within (1, 90] deg");
  }
  std::mt19937 rng(seed);
  double sum = 0.0, sum_within = 0.0;
  int count = 0, count_within = 0;
  const double lowest = std::sin(degrees_to_radians(1.0));
  const double within = std::cos(degrees_to_radians(theta_max_deg));
  while (count < pairs) {
    const Vec3 k_i = uniform_hemisphere_direction(rng), k_o = uniform_hemisphere_direction(rng);
    if (k_i.z < lowest || k_o.z < lowest) continue;
    const Rgb written = file.evaluate(k_i, k_o);
    const std::optional<Rgb> expected = brdf.evaluate(k_i, k_o);
    // Why: a BRDF without a value at a pair has nothing to compare against.
    if (!expected) continue;
    double pair = 0.0;
    for (int c = 0; c < 3; ++c) {
      const double ratio = std::log((std::max(0.0, written[c]) + 1e-3) /
                                    (std::max(0.0, (*expected)[c]) + 1e-3));
      pair += ratio * ratio;
    }
    sum += pair;
    ++count;
    if (k_i.z >= within && k_o.z >= within) {
      sum_within += pair;
      ++count_within;
    }
  }
  return {std::sqrt(sum / (3.0 * count)),
          count_within > 0 ? std::sqrt(sum_within / (3.0 * count_within)) : 0.0};
}

}  // namespace brdfmap
