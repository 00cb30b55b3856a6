// dj_brdf as a peer (issue 29): Jonathan Dupuy's public-domain BRDF toolkit (one header,
// jdupuy/dj_brdf on GitHub), the anchor the fit is measured against. Its tabular_anisotropic
// microfacet model (Dupuy et al. 2015, "Extracting Microfacet-based BRDF Parameters from
// Arbitrary Materials with Power Iterations") is built from any BRDF it can evaluate; here it
// sees the measured table as baseline B1 does (the table's multilinear interpolation with theta
// clamped at its edge), since dj_brdf takes a function and not a sample list. The result is its
// own microfacet BRDF (p22 and sigma tabulated, its Fresnel fitted), with no diffuse term.
//
// The code is compiled from a checkout named at configure time (BRDFMAP_DJ_BRDF, bench/
// CMakeLists.txt) and never copied into this repository; dj_brdf's default float precision.
#pragma once

#include <memory>

#include "table/brdf_function.h"
#include "table/brdf_table.h"

namespace brdfmap::bench {

/// dj_brdf's tabular_anisotropic(elevation_res, azimuthal_res) built from `table` (through its
/// clamped interpolation), as a BrdfFunction (0 where dj_brdf's value is not finite or a
/// direction is below the horizon).
std::shared_ptr<const BrdfFunction> fit_dj_brdf_tabular(const BrdfTable& table, int elevation_res,
                                                        int azimuthal_res);

}  // namespace brdfmap::bench
