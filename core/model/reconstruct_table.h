// Reconstructed tables: sample any BrdfFunction (a FittedBrdf in practice) on a regular grid,
// e.g. the input's own UTIA layout or a dense one up to 90 degrees.
#pragma once

#include "table/brdf_function.h"
#include "table/brdf_table.h"

namespace brdfmap {

/// Regular grid (radians): theta in {0, step, ...} up to theta_max inclusive (at most pi/2),
/// phi in {0, phi_step, ...} below 2 pi, the same for incidence and view. theta = pi/2 exactly
/// is replaced by pi/2 - 1e-6 so the direction stays above the horizon. Throws InvalidArgument
/// for non-positive steps or theta_max outside (0, pi/2].
RegularGrid regular_grid(double theta_step, double theta_max, double phi_step);

/// Evaluates `brdf` at every node of `grid` (RegularGrid order); std::nullopt values become
/// missing samples. The table has 3 channels and `grid` set.
BrdfTable reconstruct_table(const BrdfFunction& brdf, const RegularGrid& grid);

}  // namespace brdfmap
