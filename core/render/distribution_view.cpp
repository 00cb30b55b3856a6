#include "render/distribution_view.h"

#include <algorithm>
#include <cmath>
#include <string>

#include "math/errors.h"

namespace brdfmap {

void DistributionViewOptions::validate() const {
  if (theta_bins < 2 || theta_bins > 1000) {
    throw InvalidArgument("distribution view theta_bins: expected 2..1000, got " +
                          std::to_string(theta_bins));
  }
  if (phi_bins < 2 || phi_bins > 4000) {
    throw InvalidArgument("distribution view phi_bins: expected 2..4000, got " +
                          std::to_string(phi_bins));
  }
}

DistributionView distribution_view(const FittedBrdf& fitted, const BrdfTable* table,
                                   const DistributionViewOptions& options) {
  options.validate();
  DistributionView view;
  view.lobe = fitted.lobe_count() == 3 ? 1 : 0;
  const double theta_step = kHalfPi / options.theta_bins;
  const double phi_step = kTwoPi / options.phi_bins;
  for (int i = 0; i < options.theta_bins; ++i) view.theta_h.push_back((i + 0.5) * theta_step);
  for (int j = 0; j < options.phi_bins; ++j) view.phi_h.push_back((j + 0.5) * phi_step);
  const MicrofacetDensity& density = fitted.density(view.lobe);
  for (const double theta : view.theta_h) {
    for (const double phi : view.phi_h) {
      view.fitted.push_back(density.evaluate(direction_from_spherical(theta, phi)));
    }
  }
  if (table == nullptr) return view;

  const std::size_t cells = view.fitted.size();
  std::vector<double> sums(cells, 0.0);
  view.sample_counts.assign(cells, 0);
  const Lobe& lobe = fitted.lobe(view.lobe);
  const ShadowingTable& shadowing = lobe.shadowing();
  const FitParameters& parameters = fitted.parameters();
  const int first_channel = fitted.lobe_count() == 3 ? view.lobe : 0;
  const int last_channel = fitted.lobe_count() == 3 ? view.lobe : 2;
  for (const BrdfSample& sample : table->samples) {
    if (sample.missing) continue;
    const Vec3 k1 = direction_from_spherical(sample.theta_i, sample.phi_i);
    const Vec3 k2 = direction_from_spherical(sample.theta_o, sample.phi_o);
    // On or below the horizon the BRDF (and g) is not defined; the fitter skips these too.
    if (k1.z <= 1e-6 || k2.z <= 1e-6) continue;
    const Vec3 h = half_vector(k1, k2);
    const Spherical angles = spherical_from_direction(h);
    const int i = std::min(static_cast<int>(angles.theta / theta_step), options.theta_bins - 1);
    const int j = std::min(static_cast<int>(angles.phi / phi_step), options.phi_bins - 1);
    double residual = 0.0, fresnel = 0.0;
    bool finite = true;
    for (int c = first_channel; c <= last_channel; ++c) {
      finite = finite && std::isfinite(sample.value[c]);
      residual += sample.value[c] - parameters.rho_d[c] / kPi;
      fresnel += parameters.amplitude(c, k1.dot(h));
    }
    if (!finite) continue;
    const std::size_t cell = static_cast<std::size_t>(i) * options.phi_bins + j;
    ++view.sample_counts[cell];
    // Guard: a lobe without mass or a zero Fresnel factor carries no information about p.
    if (!lobe.has_mass() || !(fresnel > 1e-12)) continue;
    const double estimate = residual * lobe.inverse_factor(shadowing.g(k1), shadowing.g(k2)) / fresnel;
    if (std::isfinite(estimate)) sums[cell] += estimate;
  }
  view.observed.assign(cells, 0.0);
  view.observed_mask.assign(cells, 0);
  for (std::size_t c = 0; c < cells; ++c) {
    if (view.sample_counts[c] == 0) continue;
    view.observed_mask[c] = 1;
    view.observed[c] = std::max(0.0, sums[c] / static_cast<double>(view.sample_counts[c]));
  }
  return view;
}

}  // namespace brdfmap
