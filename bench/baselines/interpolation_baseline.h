// Baseline 1 (issue 6): the measured table's own multilinear interpolation (eq. 22) with theta
// clamped at the table's edge, so the missing region is filled from the nearest measured
// elevation: core/table's TableInterpolator with clamp_theta_to_edge.
#pragma once

#include <memory>
#include <string>

#include "table/brdf_function.h"
#include "table/brdf_table.h"

namespace brdfmap::bench {

/// True when the interpolator can be built (always, since core/table provides it).
bool interpolation_baseline_available();

/// The clamped interpolator of `table`, or null when it is unavailable (see `why`).
std::shared_ptr<const BrdfFunction> make_interpolation_baseline(const BrdfTable& table,
                                                                std::string* why = nullptr);

}  // namespace brdfmap::bench
