#include "baselines/nearest_neighbour_baseline.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "math/errors.h"

namespace brdfmap::bench {
namespace {

double squared_distance(const Vec3& a, const Vec3& b) {
  const double dx = a.x - b.x, dy = a.y - b.y, dz = a.z - b.z;
  return dx * dx + dy * dy + dz * dz;
}

}  // namespace

NearestNeighbourBrdf::NearestNeighbourBrdf(const BrdfTable& table, bool reciprocal)
    : reciprocal_(reciprocal) {
  for (const BrdfSample& s : table.samples) {
    if (s.missing) continue;
    Rgb value = s.value;
    if (table.channel_count == 1) value = {s.value[0], s.value[0], s.value[0]};
    if (!std::isfinite(value[0]) || !std::isfinite(value[1]) || !std::isfinite(value[2])) continue;
    samples_.push_back({direction_from_spherical(s.theta_i, s.phi_i),
                        direction_from_spherical(s.theta_o, s.phi_o), value});
  }
  if (samples_.empty()) {
    throw InvalidArgument("nearest-neighbour baseline: the table has no observed sample");
  }
}

std::optional<Rgb> NearestNeighbourBrdf::evaluate(const Vec3& k1, const Vec3& k2) const {
  double best = std::numeric_limits<double>::infinity();
  const Sample* nearest = &samples_.front();
  for (const Sample& s : samples_) {
    double d = squared_distance(k1, s.k1) + squared_distance(k2, s.k2);
    if (reciprocal_) d = std::min(d, squared_distance(k1, s.k2) + squared_distance(k2, s.k1));
    if (d < best) {
      best = d;
      nearest = &s;
    }
  }
  return nearest->value;
}

}  // namespace brdfmap::bench
