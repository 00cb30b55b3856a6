// Robust initial diffuse albedo: a low percentile of the samples far from the specular peak.
#include "fit/diffuse_separation.h"

#include <algorithm>
#include <cmath>
#include <utility>
#include <vector>

#include "math/incidence_direction.h"
#include "math/outgoing_direction.h"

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
  // -1 unusable, 0 near the peak, 1 far from it, 2 grazing.
  std::vector<signed char> is_far(table.samples.size(), -1);
  const double cos_limit = std::cos(settings.min_theta_h);
  IncidenceDirection incidence;
  OutgoingDirection outgoing;
  for (std::size_t i = 0; i < table.samples.size(); ++i) {
    const BrdfSample& s = table.samples[i];
    if (s.missing) continue;
    const Vec3 k1 = incidence.at(s.theta_i, s.phi_i);
    const Vec3 k2 = outgoing.at(s.theta_o, s.phi_o);
    if (k1.z <= 0.0 || k2.z <= 0.0) continue;
    // Far from the peak, and neither direction grazing: there Fresnel and the 1/(g g) factor
    // lift even a lobe's tail above the diffuse level.
    const bool grazing = std::min(k1.z, k2.z) < settings.min_cos_theta;
    is_far[i] = grazing ? 2 : half_vector(k1, k2).z <= cos_limit ? 1 : 0;
  }
  // Group the far samples by their half vector (theta_h, phi_h cell): a lobe's tail is nearly
  // constant within a group, while zero-mean noise averages out. Why: a low percentile of the
  // raw samples picks the most negative noise draws, so with additive/multiplicative noise it
  // under-estimates rho_d by ~1.3 noise sigmas; the specular residual then gets a positive floor
  // over the whole hemisphere, which EM turns into a broad, heavy tail of the lobe.
  const double theta_h_step = settings.group_theta_h;
  const int phi_groups = std::max(1, settings.group_phi_count);
  std::vector<int> group(table.samples.size(), -1);
  int group_count = 0;
  if (theta_h_step > 0.0) {
    const int theta_groups = static_cast<int>(std::ceil(kHalfPi / theta_h_step)) + 1;
    group_count = theta_groups * phi_groups;
    IncidenceDirection far_incidence;
    for (std::size_t i = 0; i < table.samples.size(); ++i) {
      if (is_far[i] != 1) continue;
      const BrdfSample& s = table.samples[i];
      const Spherical h = spherical_from_direction(
          half_vector(far_incidence.at(s.theta_i, s.phi_i), outgoing.at(s.theta_o, s.phi_o)));
      const int a = std::clamp(static_cast<int>(h.theta / theta_h_step), 0, theta_groups - 1);
      const int b = std::clamp(static_cast<int>(wrap_angle(h.phi) / kTwoPi * phi_groups), 0, phi_groups - 1);
      group[i] = a * phi_groups + b;
    }
  }
  for (int c = 0; c < 3; ++c) {
    std::vector<double> far, all, grazing;
    std::vector<std::vector<double>> members(static_cast<std::size_t>(group_count));
    for (std::size_t i = 0; i < table.samples.size(); ++i) {
      const double value = table.samples[i].value[c];
      if (is_far[i] < 0 || !std::isfinite(value)) continue;
      if (is_far[i] == 2) {
        grazing.push_back(kPi * value);
        continue;
      }
      all.push_back(kPi * value);
      if (is_far[i] == 1) far.push_back(kPi * value);
      if (group[i] >= 0) members[static_cast<std::size_t>(group[i])].push_back(kPi * value);
    }
    // Each group's mean, taken relative to its first member so that a noise-free constant group
    // gives exactly its value (a plain mean's rounding could leave a tiny positive residual
    // everywhere, which EM would fit as a lobe). The percentile is then taken over the groups
    // weighted by their sizes: small, noisy groups count little, and duplicated samples change
    // nothing.
    std::vector<std::pair<double, double>> group_means;  // (mean, samples)
    double total = 0.0;
    for (const std::vector<double>& group_values : members) {
      if (static_cast<int>(group_values.size()) < settings.min_group_size) continue;
      double offset_sum = 0.0;
      for (double v : group_values) offset_sum += v - group_values.front();
      const double n = static_cast<double>(group_values.size());
      group_means.emplace_back(group_values.front() + offset_sum / n, n);
      total += n;
    }
    if (static_cast<int>(group_means.size()) >= settings.min_groups) {
      std::sort(group_means.begin(), group_means.end());
      double cumulative = 0.0;
      double value = group_means.back().first;
      for (const auto& [mean, n] : group_means) {
        cumulative += n;
        if (cumulative >= settings.percentile * total) {
          value = mean;
          break;
        }
      }
      // Negative percentiles (noisy dark samples) mean "no measurable diffuse part".
      rho_d[c] = std::max(0.0, value);
      continue;
    }
    // Grazing samples only when nothing else is there: goniometer software tapers its values
    // to 0 towards the horizon (a Mini-Diff above 75 degrees), and a percentile over those
    // zeros would take rho_d = 0.
    std::vector<double>& pool = static_cast<int>(far.size()) >= settings.min_samples ? far
                                : !all.empty()                                    ? all
                                                                                  : grazing;
    // Negative percentiles (noisy dark samples) mean "no measurable diffuse part".
    rho_d[c] = std::max(0.0, percentile_of(pool, settings.percentile));
  }
  return rho_d;
}

}  // namespace brdfmap
