#include "table/table_summary.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "table/table_isotropy.h"

namespace brdfmap {
namespace {

void widen(AngleRange& range, double value, bool first) {
  range.min = first ? value : std::min(range.min, value);
  range.max = first ? value : std::max(range.max, value);
}

}  // namespace

TableSummary summarize_table(const BrdfTable& table) {
  TableSummary summary;
  const double nan = std::numeric_limits<double>::quiet_NaN();
  summary.sample_count = table.samples.size();
  summary.channel_count = table.channel_count;
  summary.single_phi_i = has_single_incidence_azimuth(table);
  summary.isotropic = table.isotropic || summary.single_phi_i;
  if (table.grid) {
    summary.gridded = true;
    summary.grid_shape = {table.grid->theta_i.size(), table.grid->phi_i.size(),
                          table.grid->theta_o.size(), table.grid->phi_o.size()};
  }
  summary.theta_i = summary.phi_i = summary.theta_o = summary.phi_o = AngleRange{nan, nan};
  summary.value_min = summary.value_max = Rgb{nan, nan, nan};
  const std::size_t channels = table.channel_count == 1 ? 1 : 3;
  for (const BrdfSample& s : table.samples) {
    for (std::size_t c = 0; c < channels; ++c) summary.nan_count += std::isnan(s.value[c]) ? 1 : 0;
    if (s.missing) continue;
    const bool first = summary.observed_count == 0;
    ++summary.observed_count;
    widen(summary.theta_i, s.theta_i, first);
    widen(summary.phi_i, s.phi_i, first);
    widen(summary.theta_o, s.theta_o, first);
    widen(summary.phi_o, s.phi_o, first);
    for (std::size_t c = 0; c < channels; ++c) {
      const double v = s.value[c];
      // A non-missing NaN cannot come from a reader; skip it rather than poison min/max.
      if (std::isnan(v)) continue;
      summary.value_min[c] =
          std::isnan(summary.value_min[c]) ? v : std::min(summary.value_min[c], v);
      summary.value_max[c] =
          std::isnan(summary.value_max[c]) ? v : std::max(summary.value_max[c], v);
      if (v < 0.0) ++summary.negative_count;
    }
  }
  summary.missing_count = summary.sample_count - summary.observed_count;
  summary.missing_fraction =
      summary.sample_count == 0
          ? 0.0
          : static_cast<double>(summary.missing_count) / static_cast<double>(summary.sample_count);
  return summary;
}

}  // namespace brdfmap
