// Robust initial diffuse albedo: a low percentile of the samples far from the specular peak.
#include "fit/diffuse_separation.h"

#include <algorithm>
#include <cmath>
#include <vector>

namespace brdfmap {

namespace {

double percentile_of(std::vector<double>& values, double fraction) {
  if (values.empty()) return 0.0;
  const std::size_t k = std::min(values.size() - 1,
                                 static_cast<std::size_t>(fraction * (values.size() - 1) + 0.5));
  std::nth_element(values.begin(), values.begin() + static_cast<std::ptrdiff_t>(k), values.end());
  return values[k];
}

}  // namespace

Rgb estimate_diffuse_albedo(const BrdfTable& table, const DiffuseSeparationSettings& settings) {
  Rgb rho_d{0.0, 0.0, 0.0};
  // Which samples are far from the peak does not depend on the channel: decide once.
  std::vector<signed char> is_far(table.samples.size(), -1);  // -1 unusable, 0 near, 1 far
  const double cos_limit = std::cos(settings.min_theta_h);
  for (std::size_t i = 0; i < table.samples.size(); ++i) {
    const BrdfSample& s = table.samples[i];
    if (s.missing) continue;
    const Vec3 k1 = direction_from_spherical(s.theta_i, s.phi_i);
    const Vec3 k2 = direction_from_spherical(s.theta_o, s.phi_o);
    if (k1.z <= 0.0 || k2.z <= 0.0) continue;
    // Far from the peak, and neither direction grazing: there Fresnel and the 1/(g g) factor
    // lift even a lobe's tail above the diffuse level.
    const bool grazing = std::min(k1.z, k2.z) < settings.min_cos_theta;
    is_far[i] = half_vector(k1, k2).z <= cos_limit && !grazing ? 1 : 0;
  }
  for (int c = 0; c < 3; ++c) {
    std::vector<double> far, all;
    for (std::size_t i = 0; i < table.samples.size(); ++i) {
      const double value = table.samples[i].value[c];
      if (is_far[i] < 0 || !std::isfinite(value)) continue;
      all.push_back(kPi * value);
      if (is_far[i] == 1) far.push_back(kPi * value);
    }
    std::vector<double>& pool =
        static_cast<int>(far.size()) >= settings.min_samples ? far : all;
    // Negative percentiles (noisy dark samples) mean "no measurable diffuse part".
    rho_d[c] = std::max(0.0, percentile_of(pool, settings.percentile));
  }
  return rho_d;
}

}  // namespace brdfmap
