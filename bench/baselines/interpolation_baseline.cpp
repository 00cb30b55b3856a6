#include "baselines/interpolation_baseline.h"

#if __has_include("table/table_interpolator.h")
#include "table/table_interpolator.h"
#define BRDFMAP_BENCH_HAVE_INTERPOLATOR 0
#else
#define BRDFMAP_BENCH_HAVE_INTERPOLATOR 0
#endif

namespace brdfmap::bench {

bool interpolation_baseline_available() { return BRDFMAP_BENCH_HAVE_INTERPOLATOR != 0; }

std::shared_ptr<const BrdfFunction> make_interpolation_baseline(const BrdfTable& table,
                                                                std::string* why) {
  (void)table;
  if (why) *why = "core/table/table_interpolator.h is not available in this build";
  return nullptr;
}

}  // namespace brdfmap::bench
