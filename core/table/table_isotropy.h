// Tables that are isotropic by construction: a goniometer measures in one plane of incidence
// (a single phi_i), so such a table holds only f(theta_i, theta_o, phi_o - phi_i) and cannot
// show any dependence on the absolute azimuth.
#pragma once

#include "table/brdf_table.h"

namespace brdfmap {

/// True when the table has observed samples and all of them share one phi_i (within 1e-9 rad,
/// modulo 2 pi). A gridded table qualifies when its phi_i axis has a single value.
bool has_single_incidence_azimuth(const BrdfTable& table);

/// Sets table.isotropic when the table is isotropic by construction (one phi_i) or when
/// `declared` (the caller knows the material is isotropic; recorded as metadata
/// isotropy_declared = yes). Never clears the flag (MERL tables are isotropic by their
/// half/difference layout). One phi_i makes the *table* a function of phi_o - phi_i (what the
/// interpolator relies on), not the material: an anisotropic lobe measured in one plane still
/// shows its ellipse over phi_o, so the fitter decides from the data unless it was declared.
void mark_isotropy(BrdfTable& table, bool declared);

}  // namespace brdfmap
