#include "model/evaluate_directions.h"

namespace brdfmap {

std::vector<Rgb> evaluate_at_degrees(const BrdfFunction& brdf,
                                     const std::vector<DegreeDirections>& directions) {
  std::vector<Rgb> values;
  values.reserve(directions.size());
  for (const DegreeDirections& d : directions) {
    const Vec3 k1 = direction_from_spherical(degrees_to_radians(d[0]), degrees_to_radians(d[1]));
    const Vec3 k2 = direction_from_spherical(degrees_to_radians(d[2]), degrees_to_radians(d[3]));
    values.push_back(brdf.evaluate(k1, k2).value_or(Rgb{0.0, 0.0, 0.0}));
  }
  return values;
}

}  // namespace brdfmap
