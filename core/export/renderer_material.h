// Scene-file text for the GGX stand-in (export/ggx_approximation.h) in three renderers' own
// material vocabularies. Each text begins with comments stating the stand-in's rel_rms_cos
// against the reconstruction and the tangent rotation the renderer has to apply itself (none
// of the three materials has a rotation parameter that means the same in every renderer).
//
// Which material: a stand-in with a metal's reflectance (some r0_c >= 0.2; dielectrics have
// 0.02-0.08) and a diffuse term small next to it (every rho_d_c < 0.1 max r0) or without a
// diffuse term (every rho_d_c < 0.01) is a conductor whose
// normal-incidence reflectance is r0 (eta = 1, k = 2 sqrt(r0 / (1 - r0)) reproduces r0 exactly,
// which is what pbrt-v4's "reflectance" parameter does); otherwise a diffuse base under a
// dielectric coat whose IOR gives the channels' mean r0, n = (1 + sqrt r0) / (1 - sqrt r0).
// The coat's Fresnel is then white: a coloured r0 on a diffuse material is lost (the relRMS in
// the comments is the stand-in's, not the renderer's rendition of it).
//
// pbrt-v4's coateddiffuse is layered: its reflectance is the Lambertian base under the coat,
// and light reaches the viewer only through the coat, with internal reflections between. The
// pbrt export writes the base whose layered albedo at normal incidence is the stand-in's
// rho_d (coated_diffuse_base), with maxdepth high enough that the bounces converge.
//
// Mitsuba 3's root element carries version="3.0.0" (its parser requires it on the root of a
// file that is loaded or <include>d; an element pasted inside a <scene> must not have it).
// MaterialX's standard_surface turns the anisotropy by specular_rotation x 360 deg, so the
// document carries the tangent rotation and tells the user not to rotate the frame as well.
#pragma once

#include <string>

#include "export/ggx_approximation.h"
#include "export/renderer_bsdf.h"

namespace brdfmap {

enum class RendererMaterial { conductor, coated_diffuse };

/// Largest diffuse albedo, relative to the largest r0, that a conductor leaves out.
constexpr double kMetalDiffuseShare = 0.1;

/// conductor when every rho_d_c < 0.01, or some r0_c >= 0.2 and every rho_d_c <
/// kMetalDiffuseShare max r0; else coated_diffuse.
RendererMaterial renderer_material(const GgxParameters& ggx);

/// Unpolarised Fresnel reflectance of a smooth dielectric interface for cos theta_i and the
/// relative index eta (transmitted over incident side; eta < 1 from the denser side, 1 past
/// the critical angle).
double dielectric_fresnel(double cos_i, double eta);

/// The pbrt-v4 coateddiffuse coat the export writes: its layer thickness and bounce limit.
constexpr double kPbrtCoatThickness = 0.01;
constexpr int kPbrtCoatMaxDepth = 64;

/// The diffuse albedo at normal incidence of a Lambertian base `rho` under a smooth dielectric
/// coat of IOR `eta` with a non-scattering layer of `thickness` between (pbrt-v4's
/// coateddiffuse with albedo 0), every internal bounce followed:
///   A = (1 - F(1)) exp(-t) rho E / (1 - rho R),
/// E = <(1 - F_in(mu)) e(mu)>, R = <F_in(mu) e(mu)^2>, e(mu) = exp(-t / mu), <.> the
/// cosine-weighted average over the hemisphere inside the coat.
double coated_diffuse_albedo(double rho, double eta, double thickness);

/// R of coated_diffuse_albedo: the fraction the coat sends back down, <F_in(mu) e(mu)^2>.
double coat_internal_reflectance(double eta, double thickness);

/// k of a conductor with eta = 1 whose normal-incidence reflectance is r0 (clamped to 0.999):
/// r0 = k^2 / (4 + k^2), k = 2 sqrt(r0 / (1 - r0)).
Rgb conductor_k(const Rgb& r0);

/// The base albedo whose coated_diffuse_albedo is `albedo`, clamped to [0, 1].
double coated_diffuse_base(double albedo, double eta, double thickness);

/// The dielectric IOR whose normal-incidence reflectance is the channels' mean r0.
double coat_ior(const GgxParameters& ggx);

/// Mitsuba 3 <bsdf> element: roughconductor (eta, k, alpha_u, alpha_v), roughplastic
/// (isotropic stand-ins: alpha, diffuse_reflectance, int_ior) or principled (anisotropic
/// diffuse stand-ins: base_color, roughness, anisotropic, eta). `source` names the fit.
/// With `rendition` (renderer_stand_in for Mitsuba) the colour written is its
/// diffuse_parameter and the stated relRMS that of Mitsuba's formula; without, rho_d and the
/// GGX + Lambert stand-in's relRMS.
std::string mitsuba_material(const GgxApproximation& approximation, const std::string& source,
                             const RendererStandIn* rendition = nullptr);

/// pbrt-v4 MakeNamedMaterial: conductor (reflectance, uroughness, vroughness) or
/// coateddiffuse (reflectance = coated_diffuse_base of rho_d, uroughness, vroughness, eta,
/// thickness, maxdepth), remaproughness false.
/// With `rendition` the base is its diffuse_parameter (fitted through pbrt's layering) and the
/// stated relRMS that of pbrt's formula.
std::string pbrt_material(const GgxApproximation& approximation, const std::string& source,
                          const RendererStandIn* rendition = nullptr);

/// MaterialX 1.38 document with one standard_surface node and its surfacematerial.
/// With `rendition` base_color is its diffuse_parameter and the stated relRMS standard_surface's.
std::string materialx_document(const GgxApproximation& approximation, const std::string& source,
                               const RendererStandIn* rendition = nullptr);

}  // namespace brdfmap
