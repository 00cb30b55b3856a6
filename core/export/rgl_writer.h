// Writes a BRDF as an RGL tensor file (.bsdf, formats/rgl_format.h): the layout Mitsuba 3's
// and pbrt-v4's `measured` materials load, so a renderer gets the whole fitted model instead
// of a stand-in.
//
// The file's parameterisation is chosen for the BRDF being written:
//   * a warp density D_w(m) = (1 - w) D_GGX(m; alpha) + w / pi, alpha estimated from the
//     BRDF's lobe at normal incidence (half width of its specular excess above its floor),
//     w = 0.7 (isotropic) or 0.5 (anisotropic):
//     written as the ndf field, with sigma its projected area in closed form,
//     sigma(theta) = (1 - w) cos theta (1 + Lambda_GGX(theta)) + w (1 + cos theta) / 2;
//   * the vndf field, per incidence, is the density of u_m under D_w(m) where the mirrored
//     direction k_o lies above the horizon (and one vndf node beyond), zero elsewhere: the
//     value grid covers the half vectors of valid pairs, dense where the lobe is, and a grid
//     point stands for nearly the same half vector in neighbouring theta_i slices;
//   * the value grid holds f_r(k_i, k_o) 4 sigma(u_i) cos theta_o / D_w(u_m) at each node
//     (D_w and sigma as the loaders interpolate them, so the node reproduces f_r exactly);
//     a node whose k_o is below the horizon holds the same expression with cos theta_o < 0
//     and f_r taken at k_o mirrored above it: a linear continuation, so that the cells
//     crossing the horizon interpolate a function that is smooth there;
//   * the luminance field (used for sampling only) is the value grid's mean channel clamped
//     at 0, times (k_i . m): the loaders' sampling density is then proportional to the mean
//     channel of f_r cos theta_o.
// Accuracy (tests/export/test_rgl_round_trip.cpp, evaluated as the loaders interpolate, over
// direction pairs uniform on the hemisphere above 1 deg elevation, default options): log RMS
// 0.021 for GGX lobes alpha 0.15 and 0.4, 0.027 for alpha 0.05, 0.061 for alpha 0.012; with
// both directions within 80 deg 0.005-0.008 and 0.024. The error sits at grazing pairs,
// where f_r is an interpolated value divided by a small cos theta_o. Anisotropic fits: 0.14
// (0.018 within 80 deg) in a 39 MB file.
// Isotropic BRDFs are written with one phi_i (the half vector's azimuth relative to phi_i);
// anisotropic ones with phi_i nodes over [-pi, pi] (no symmetry reduction, the form pbrt-v4
// also requires). RGB files (field rgb) are for Mitsuba's RGB variants; spectral files (fields
// wavelengths and spectra: pbrt-v4's measured material, Mitsuba's spectral variants) hold per
// band a mix of the node's R, G and B: smooth primaries (Gaussians at 610, 545, 450 nm) mixed
// so that the reduction to RGB of formats/spectral_to_rgb.h gives the RGB back exactly. A
// saturated colour can need a band below zero, which pbrt-v4 clamps.
#pragma once

#include <cstddef>
#include <string>

#include "table/brdf_function.h"

namespace brdfmap {

struct RglWriteOptions {
  std::size_t theta_i_nodes = 16;  ///< incidence nodes theta_k = 89 deg sin(90 deg k / (n - 1))
  std::size_t phi_i_nodes = 25;    ///< anisotropic only: nodes over [-pi, pi]
  std::size_t grid_x = 64;         ///< value-grid nodes along the warped elevation
  std::size_t grid_y = 64;         ///< value-grid nodes along the (relative) azimuth
  std::size_t warp_nodes = 128;    ///< nodes of the ndf, sigma and vndf fields along theta
  std::size_t warp_azimuths = 64;  ///< nodes of the vndf field along the azimuth
  int threads = 2;                 ///< worker threads (>= 1)
  /// A spectral file (fields wavelengths and spectra, as pbrt-v4 and Mitsuba's spectral
  /// variants read) instead of an RGB one (field rgb, Mitsuba's RGB variants).
  bool spectral = false;
  std::size_t spectral_bands = 21;  ///< spectral files: bands evenly over 380-780 nm (>= 3)
};

/// The lobe width alpha of the warp density (header comment), in [0.01, 1].
double rgl_warp_alpha(const BrdfFunction& brdf);

/// The bytes of the .bsdf file of `brdf`. `description` is stored as the description field.
/// Throws InvalidArgument for options outside their range.
std::string rgl_bytes(const BrdfFunction& brdf, bool isotropic, const std::string& description,
                      const RglWriteOptions& options = {});

}  // namespace brdfmap
