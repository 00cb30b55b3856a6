#include "table/table_isotropy.h"

#include <cmath>

namespace brdfmap {

bool has_single_incidence_azimuth(const BrdfTable& table) {
  if (table.grid) {
    return table.grid->phi_i.size() == 1 && table.observed_count() > 0;
  }
  const BrdfSample* first = nullptr;
  for (const BrdfSample& s : table.samples) {
    if (s.missing) continue;
    if (!first) {
      first = &s;
      continue;
    }
    if (std::fabs(std::remainder(s.phi_i - first->phi_i, kTwoPi)) > 1e-9) return false;
  }
  return first != nullptr;
}

void mark_isotropy(BrdfTable& table, bool declared) {
  if (declared) table.metadata["isotropy_declared"] = "yes";
  if (declared || has_single_incidence_azimuth(table)) table.isotropic = true;
}

}  // namespace brdfmap
