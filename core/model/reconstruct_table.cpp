// Sampling a BrdfFunction on a regular grid.
#include "model/reconstruct_table.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "math/errors.h"

namespace brdfmap {

RegularGrid regular_grid(double theta_step, double theta_max, double phi_step) {
  if (!(theta_step > 0.0) || !(phi_step > 0.0) || !std::isfinite(theta_step) ||
      !std::isfinite(phi_step)) {
    throw InvalidArgument("regular_grid: theta_step and phi_step must be positive");
  }
  if (!(theta_max > 0.0) || theta_max > kHalfPi + 1e-9) {
    throw InvalidArgument("regular_grid: theta_max must be in (0, 90] degrees");
  }
  RegularGrid grid;
  // Tolerance: steps like 7.5 degrees must reach theta_max despite rounding.
  for (double t = 0.0; t <= theta_max + 1e-9; t += theta_step) {
    // Exactly 90 degrees is on the horizon where a BRDF is zero by convention; nudge inside.
    grid.theta_i.push_back(std::min(t, kHalfPi - 1e-6));
  }
  for (int j = 0; j * phi_step < kTwoPi - 1e-9; ++j) grid.phi_i.push_back(j * phi_step);
  grid.theta_o = grid.theta_i;
  grid.phi_o = grid.phi_i;
  return grid;
}

BrdfTable reconstruct_table(const BrdfFunction& brdf, const RegularGrid& grid) {
  BrdfTable table;
  table.channel_count = 3;
  table.grid = grid;
  table.samples = regular_grid_samples(grid);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  for (BrdfSample& s : table.samples) {
    const auto value = brdf.evaluate(direction_from_spherical(s.theta_i, s.phi_i),
                                     direction_from_spherical(s.theta_o, s.phi_o));
    if (value) {
      s.value = *value;
    } else {
      s.missing = true;
      s.value = {nan, nan, nan};
    }
  }
  table.metadata["source_format"] = "reconstruction";
  return table;
}

}  // namespace brdfmap
