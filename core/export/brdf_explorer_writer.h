// Writes a fitted BRDF as a BRDF Explorer `.brdf` file: an `analytic` document whose shader is
// GLSL defining vec3 BRDF(vec3 L, vec3 V, vec3 N, vec3 X, vec3 Y), the fitted model itself
// (model/fitted_brdf.h) rather than a stand-in:
//
//   f_c = rho_d_c / pi + p(h) <h.n> F_c(k1.h) / (4 g(k1) g(k2)),
//
// with k1 = L and k2 = V expressed in the frame (X, Y, N) (the model is reciprocal, so which is
// which does not matter). What the shader holds, per lobe:
//
//   * p(h): the elliptical form with the closed-form (Student-t) profile as a formula; the
//     mixture profile u(zeta) and the mixtures of the other forms (separable, slope, disk) as
//     `const float` tables of the mixture on a fine uniform grid, interpolated linearly (zero
//     outside the tabulated span, wrapped when the mixture is periodic) -- the scheme of
//     MixtureLookup, which the renderer and the fitter use too;
//   * g(k): the shadowing table's node values (model/shadowing_table.h: theta nodes dense at the
//     horizon, phi every 2 pi / n), interpolated bilinearly as ShadowingTable::g does, with the
//     same floor; one row of theta values when the lobe is isotropic;
//   * <h.n>, the amplitude F_c(c) = r0_c + rise_c (1 - c)^n and rho_d.
//
// Every table is preceded by its grid constants (`_lo`, `_step`, `_count`), so a reader can
// interpolate it without knowing this file (the tests do). Numbers are written with 9
// significant digits, which a 32-bit float holds exactly.
//
// The `::begin parameters` block declares two toggles, `show_diffuse` and `show_specular` (bool, on),
// for looking at either term alone in BRDF Explorer.
#pragma once

#include <string>

#include "model/fitted_brdf.h"
#include "model/shadowing_table.h"

namespace brdfmap {

struct BrdfExplorerOptions {
  int mixture_nodes = 1024;  ///< nodes of each tabulated mixture (>= 2)
  /// The resolution the FittedBrdf's shadowing tables were built with (FittedBrdf's default).
  ShadowingResolution shadowing;
};

/// The text of the .brdf file. `source` names the fit in its comments. Throws InvalidArgument
/// for mixture_nodes < 2 or a non-finite value in the model.
std::string brdf_explorer_document(const FittedBrdf& brdf, const std::string& source,
                                   const BrdfExplorerOptions& options = {});

/// The GLSL between `::begin shader` and `::end shader` of a .brdf document (empty when there
/// is none): what a compiler check wraps into a fragment shader.
std::string brdf_explorer_shader(const std::string& document);

}  // namespace brdfmap
