// Scene-file text for the GGX stand-in (export/ggx_approximation.h) in three renderers' own
// material vocabularies. Each text begins with comments stating the stand-in's rel_rms_cos
// against the reconstruction and the tangent rotation the renderer has to apply itself (none
// of the three materials has a rotation parameter that means the same in every renderer).
//
// Which material: a stand-in with a metal's reflectance (some r0_c >= 0.2; dielectrics have
// 0.02-0.08) or without a diffuse term (every rho_d_c < 0.01) is a conductor whose
// normal-incidence reflectance is r0 (eta = 1, k = 2 sqrt(r0 / (1 - r0)) reproduces r0 exactly,
// which is what pbrt-v4's "reflectance" parameter does); otherwise a diffuse base under a
// dielectric coat whose IOR gives the channels' mean r0, n = (1 + sqrt r0) / (1 - sqrt r0).
// The coat's Fresnel is then white: a coloured r0 on a diffuse material is lost (the relRMS in
// the comments is the stand-in's, not the renderer's rendition of it).
#pragma once

#include <string>

#include "export/ggx_approximation.h"

namespace brdfmap {

enum class RendererMaterial { conductor, coated_diffuse };

/// conductor when some r0_c >= 0.2 or every rho_d_c < 0.01, else coated_diffuse.
RendererMaterial renderer_material(const GgxParameters& ggx);

/// The dielectric IOR whose normal-incidence reflectance is the channels' mean r0.
double coat_ior(const GgxParameters& ggx);

/// Mitsuba 3 <bsdf> element: roughconductor (eta, k, alpha_u, alpha_v), roughplastic
/// (isotropic stand-ins: alpha, diffuse_reflectance, int_ior) or principled (anisotropic
/// diffuse stand-ins: base_color, roughness, anisotropic, eta). `source` names the fit.
std::string mitsuba_material(const GgxApproximation& approximation, const std::string& source);

/// pbrt-v4 MakeNamedMaterial: conductor (reflectance, uroughness, vroughness) or
/// coateddiffuse (reflectance, uroughness, vroughness, eta), remaproughness false.
std::string pbrt_material(const GgxApproximation& approximation, const std::string& source);

/// MaterialX 1.38 document with one standard_surface node and its surfacematerial.
std::string materialx_document(const GgxApproximation& approximation, const std::string& source);

}  // namespace brdfmap
