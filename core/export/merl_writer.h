// Writes a BRDF as a MERL .binary file (the layout formats/merl_format.h reads): for every cell
// (theta_h, theta_d, phi_d) the value at the cell centre, divided by the MERL channel scales
// (R 1/1500, G 1.15/1500, B 1.66/1500), so that a MERL reader recovers f_r.
//
// MERL tables are isotropic: phi_h is not stored. An isotropic BRDF is written exactly (any
// phi_h gives the same value; phi_h = 0 is used). For an anisotropic one the file holds the
// azimuthal average over `azimuths` equally spaced phi_h, the isotropic BRDF closest to it in
// the least-squares sense at each (theta_h, theta_d, phi_d). Cells whose incident or outgoing
// direction lies below the horizon hold 0 (no reflection there; readers skip or clamp them).
#pragma once

#include <cstddef>
#include <string>

#include "table/brdf_function.h"

namespace brdfmap {

struct MerlWriteOptions {
  bool average_azimuths = false;  ///< average over phi_h (for anisotropic BRDFs)
  int azimuths = 8;               ///< phi_h samples of the average (>= 1)
  int threads = 2;                ///< worker threads (>= 1)
};

/// The 34,992,012 bytes of the file. Throws InvalidArgument for azimuths or threads < 1.
std::string merl_bytes(const BrdfFunction& brdf, const MerlWriteOptions& options = {});

}  // namespace brdfmap
