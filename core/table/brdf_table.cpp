#include "table/brdf_table.h"

#include <algorithm>

namespace brdfmap {

std::size_t BrdfTable::observed_count() const {
  return static_cast<std::size_t>(std::count_if(samples.begin(), samples.end(),
                                                [](const BrdfSample& s) { return !s.missing; }));
}

}  // namespace brdfmap
