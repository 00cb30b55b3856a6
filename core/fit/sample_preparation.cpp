#include "fit/sample_preparation.h"

#include <algorithm>
#include <cmath>

#include "math/incidence_direction.h"
#include "math/outgoing_direction.h"

namespace brdfmap {

PreparedSamples prepare_samples(const BrdfTable& table) {
  PreparedSamples out;
  out.samples.reserve(table.samples.size());
  IncidenceDirection incidence;
  OutgoingDirection outgoing;
  for (const BrdfSample& s : table.samples) {
    if (s.missing) continue;
    if (!std::isfinite(s.value[0]) || !std::isfinite(s.value[1]) || !std::isfinite(s.value[2])) continue;
    PreparedSample p;
    p.k1 = incidence.at(s.theta_i, s.phi_i);
    p.k2 = outgoing.at(s.theta_o, s.phi_o);
    // On or below the horizon the BRDF is not defined (and g may vanish): skip.
    if (p.k1.z <= 1e-6 || p.k2.z <= 1e-6) continue;
    p.h = half_vector(p.k1, p.k2);
    p.theta_i = s.theta_i;
    p.phi_i = wrap_angle(s.phi_i);
    p.theta_o = s.theta_o;
    p.phi_o = wrap_angle(s.phi_o);
    p.cos_d = std::clamp(p.k1.dot(p.h), 0.0, 1.0);
    p.weight = p.k1.z * p.k1.z;
    p.value = s.value;
    out.samples.push_back(p);
    // phi_i is meaningless at normal incidence.
    if (s.theta_i > 1e-6) out.incidence_azimuths.push_back(p.phi_i);
  }
  return out;
}

void place_samples(const DistributionGrid& grid, std::vector<PreparedSample>& samples,
                   const DistinctDirections* half_vectors) {
  if (!half_vectors || half_vectors->of_sample.size() != samples.size()) {
    for (PreparedSample& s : samples) {
      s.cell = grid.locate(s.h);
      s.value_factor = grid.value_factor(s.h);
    }
    return;
  }
  // Both are functions of h alone: once per distinct half vector.
  std::vector<int> cells;
  std::vector<double> factors;
  grid.place_all(half_vectors->directions, cells, factors);
  for (std::size_t i = 0; i < samples.size(); ++i) {
    const std::size_t j = static_cast<std::size_t>(half_vectors->of_sample[i]);
    samples[i].cell = cells[j];
    samples[i].value_factor = factors[j];
  }
}

}  // namespace brdfmap
