#include "baselines/interpolation_baseline.h"

#include "table/table_interpolator.h"

namespace brdfmap::bench {

bool interpolation_baseline_available() { return true; }

std::shared_ptr<const BrdfFunction> make_interpolation_baseline(const BrdfTable& table,
                                                                std::string* why) {
  try {
    InterpolatorOptions options;
    options.clamp_theta_to_edge = true;
    return std::make_shared<TableInterpolator>(table, options);
  } catch (const std::exception& e) {
    if (why) *why = e.what();
    return nullptr;
  }
}

}  // namespace brdfmap::bench
