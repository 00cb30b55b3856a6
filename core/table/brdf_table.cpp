#include "table/brdf_table.h"

#include <algorithm>

namespace brdfmap {

std::vector<BrdfSample> regular_grid_samples(const RegularGrid& grid) {
  std::vector<BrdfSample> samples;
  samples.reserve(grid.size());
  for (double theta_i : grid.theta_i)
    for (double phi_i : grid.phi_i)
      for (double theta_o : grid.theta_o)
        for (double phi_o : grid.phi_o) {
          BrdfSample s;
          s.theta_i = theta_i;
          s.phi_i = phi_i;
          s.theta_o = theta_o;
          s.phi_o = phi_o;
          samples.push_back(s);
        }
  return samples;
}

std::size_t BrdfTable::observed_count() const {
  return static_cast<std::size_t>(std::count_if(samples.begin(), samples.end(),
                                                [](const BrdfSample& s) { return !s.missing; }));
}

}  // namespace brdfmap
