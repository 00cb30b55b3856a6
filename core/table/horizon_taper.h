// Goniometer software that tapers its values to 0 towards the horizon. A Light Tec Mini-Diff V2
// writes every scan up to theta_s = 90 deg but ramps the values linearly from their value at
// 75 deg down to 0 at 90 deg; no BRDF does that (f_r of a diffuse body stays flat towards the
// horizon, a lobe's grows). A fit that takes the ramp as reflectance bends its body down at
// grazing for every direction. This detects the taper from the values alone, so that the
// readers can mark the ramp missing and say so (formats/read_any_table.h).
//
// Gridded tables only (the readers of scan files build the grid; a scattered table has no
// scans). A scan is the samples of one (theta_i, phi_i, phi_o) with theta_o nodes up to the horizon
// (>= 88 deg) and at least 6 nodes above 60 deg. It is tapered when its value (the channels'
// mean) at the last node is below 10 % of its median over 50-65 deg. The table is tapered when
// at least 10 scans qualify and 80 % of them are tapered. The ramp's start: per tapered scan,
// a line v = a (top - theta) through the nodes within 10 deg below the last one (least squares
// through 0 at the last node) meets the plateau (the median over the nodes 15-18 deg below the
// last one) at top - plateau / a; the start is the theta_o node nearest the median over the
// scans. Ramps up to 15 deg long (the Mini-Diff's) are read exactly.
#pragma once

#include <cstddef>
#include <optional>

#include "table/brdf_table.h"

namespace brdfmap {

struct HorizonTaper {
  double start_deg = 90.0;  ///< the last theta node before the ramp (the largest trustworthy theta)
  std::size_t scans = 0;    ///< scans that reach the horizon
  std::size_t tapered = 0;  ///< of them, tapered
};

/// The table's horizon taper, or std::nullopt when its values do not fall to 0 there.
std::optional<HorizonTaper> detect_horizon_taper(const BrdfTable& table);

}  // namespace brdfmap
