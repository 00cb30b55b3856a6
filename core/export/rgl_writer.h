// Writes a BRDF as an RGL tensor file (.bsdf, formats/rgl_format.h): the layout Mitsuba 3's
// and pbrt-v4's `measured` materials load, so a renderer gets the whole fitted model instead
// of a stand-in.
//
// The file's parameterisation is chosen for the BRDF being written:
//   * a warp density D_w(m) = (1 - w) D_GGX(m; alpha) + w / pi, alpha estimated from the
//     BRDF's lobe at normal incidence (half width of its specular excess above its floor;
//     that GGX width plus 0.02 in isotropic files, where the lobe's tail then keeps its
//     nodes), w = 0.7; anisotropic files an elliptical GGX lobe instead, its axes and widths
//     from the half widths along four azimuths (each width widened in quadrature by 0.11),
//     w = 0.25, so that the value (f_r over D_w) varies slowly over an elongated lobe too:
//     written as the ndf field (anisotropic files: 256 azimuths), with sigma its projected
//     area in closed form, sigma(theta, phi) = (1 - w) cos theta (1 + Lambda_GGX(theta;
//     alpha(phi))) + w (1 + cos theta) / 2 (alpha(phi) the lobe's width along phi);
//   * the vndf field, per incidence, is a density of u_m that puts the horizon on one column
//     of the value grid: along each of its rows (azimuths phi_m) it is D_w(m) up to the
//     half vector whose mirrored direction k_o lies on the horizon (in closed form) and on
//     past it, until the row's share 1 - h / (n - 1) of its mass lies above the horizon
//     (h = horizon_columns, n = grid_nodes), then zero. The value grid's column
//     x = 1 - h / (n - 1) is
//     then the horizon in every row and every theta_i slice, so the loaders' interpolation
//     across rows and slices puts the zero of the value where cos theta_o is zero, and the
//     value grid covers the half vectors of valid pairs, dense where the lobe is;
//     anisotropic files add to each row's density a ramp at its horizon (twice the row's
//     mean density, 12 vndf nodes either side), so that the columns just above the horizon,
//     where f_r is the value over a small cos theta_o, lie close together;
//   * the value grid holds f_r(k_i, k_o) 4 sigma(u_i) cos theta_o / D_w(u_m) at each node
//     (D_w and sigma as the loaders interpolate them, so the node reproduces f_r exactly);
//     a node whose k_o is below the horizon (the last h columns) holds 0: measured against
//     the continuation linear in cos theta_o (f_r at k_o mirrored above the horizon times a
//     negative cos theta_o), equal where the horizon is on its column and far better where
//     the interpolation mixes such nodes into pairs above the horizon (negative ones take
//     the value to 0 there);
//   * anisotropic files (RglWriteOptions::least_squares_values) then replace each slice's
//     node values by those whose bilinear interpolation best matches that value at the
//     nodes and the cells' centres in the round trip's log scale (weighted least squares;
//     nodes past the horizon stay 0, cells with a corner past it are left out, results
//     clamped at 0): a point-sampled grid errs to one side across a curved cell;
//   * the luminance field (used for sampling only) is chosen so that the loaders' sampling
//     density of k_o, luminance(s) vndf(u_m) / (2 pi^2 u sin theta_m 4 (k_i . m)), is
//     proportional to the mean channel of f_r cos theta_o (the value's mean clamped at 0).
//   * isotropic files only: the vndf's rows are scaled so that the value grid's rows follow
//     each row's mass plus how fast the horizon moves with the azimuth (rgl_writer.cpp,
//     vndf_grid): at grazing incidence the horizon swings from near the normal to near
//     90 deg within a few degrees of azimuth, and rows placed by mass alone left about 1.5
//     rows there (what held an alpha 0.012 lobe at 0.024).
// Accuracy (tests/export/test_rgl_round_trip.cpp, evaluated as the loaders interpolate, over
// 20,000 direction pairs uniform on the hemisphere above 1 deg elevation, the exports'
// options rgl_default_options): log RMS 0.0070, 0.0062, 0.0063 and 0.0074 for lobes of alpha
// 0.4, 0.15, 0.05 and 0.012 (with both directions within 80 deg 0.0028-0.0051), in
// a 3.9 MB file (24 theta_i x 96 x 96). Most of what is left sits at grazing pairs (theta_i or
// theta_o above 85 deg). Anisotropic fits (20 theta_i x 61 phi_i, 56 x 56, 81 MB; theta_i
// nodes moved towards grazing, least-squares node values, rgl_writer.cpp): 0.0128 (0.0079
// within 80 deg) for a lobe of alpha 0.2 x 0.067, 0.0137 (0.0095) for a GGX-profile lobe of
// 0.35 x 0.05 and 0.0189 (0.0155) for one of 0.3 x 0.02; the suite's satin and brushed fits
// 0.0175 and 0.0135 (bench/REPORT.md gives six seeds: worst seed 0.0180 and 0.0145; over
// seeds 29, 31, 37, 41, 43, 47 0.0194 and 0.0146). With point values at the nodes they were
// 0.0145, 0.0151, 0.0223, 0.0193 and 0.0166 (worst seeds of satin and the 0.3 x 0.02 lobe
// 0.0211 and 0.0241); with a round warp lobe satin and brushed were 0.032 and 0.082. What
// is left is mostly at grazing theta_o (above 85 deg, where f_r is the value over a small
// cos theta_o) and comes from the loaders' linear interpolation between theta_i and phi_i
// slices: the horizon of a value-grid row moves nonlinearly with k_i (fastest where m is at
// right angles to k_i's plane at grazing incidence), and the interpolated horizon misses it.
// Redistributing nodes bought little (satin, point values, six seeds of 10,000 pairs:
// 0.0167): 81 instead of 61 phi_i with 48 vndf azimuths (101 MB) 0.0165, 60 x 60 value
// grids (88 MB) 0.0184, 96 vndf azimuths (91 MB) 0.0166.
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

/// The file's resolution. rgl_default_options gives the exports' defaults for either kind;
/// the anisotropic export's are these member defaults but for theta_i_exponent (0.8),
/// horizon_columns (8) and least_squares_values (true).
struct RglWriteOptions {
  /// Incidence nodes theta_k = 89 deg sin(90 deg (k / (n - 1))^q), q = theta_i_exponent.
  std::size_t theta_i_nodes = 20;
  /// q of the incidence nodes, in (0, 1]: below 1 the nodes move towards grazing incidence,
  /// where a value-grid row's horizon moves fastest with the incidence (rgl_writer.cpp).
  double theta_i_exponent = 1.0;
  std::size_t phi_i_nodes = 61;    ///< anisotropic only: nodes over [-pi, pi]
  /// Value-grid nodes along the warped elevation and along the (relative) azimuth: one
  /// number, since both loaders refuse a value grid that is not square.
  std::size_t grid_nodes = 56;
  /// Value-grid columns past the horizon (the vndf's share of each row below it, header
  /// comment): < grid_nodes - 1.
  std::size_t horizon_columns = 6;
  std::size_t warp_nodes = 64;     ///< nodes of the ndf, sigma and vndf fields along theta
  std::size_t warp_azimuths = 64;  ///< nodes of the vndf field along the azimuth
  /// Anisotropic files: nodes of the ndf and sigma fields along the azimuth (isotropic ones
  /// hold 2, the fields depending on theta alone).
  std::size_t density_azimuths = 256;
  /// Node values fitted by least squares to the value between the nodes as the loaders
  /// interpolate it within a slice, instead of the value at the nodes (rgl_writer.cpp,
  /// SliceWriter::fit_values); the anisotropic export's default (isotropic files meet their
  /// bounds with point values and were not measured with it).
  bool least_squares_values = false;
  int threads = 2;                 ///< worker threads (>= 1)
  /// A spectral file (fields wavelengths and spectra, as pbrt-v4 and Mitsuba's spectral
  /// variants read) instead of an RGB one (field rgb, Mitsuba's RGB variants).
  bool spectral = false;
  std::size_t spectral_bands = 21;  ///< spectral files: bands evenly over 380-780 nm (>= 3)
};

/// The options the exports use: isotropic files 24 theta_i nodes (q = 1), a 96 x 96 value
/// grid and 12 columns past the horizon; anisotropic ones 20 theta_i nodes with q = 0.8 x 61
/// phi_i nodes, 56 x 56, 8 columns, least-squares node values.
RglWriteOptions rgl_default_options(bool isotropic);

/// The GGX width alpha of the BRDF's lobe at half maximum (the warp density's, header
/// comment, plus 0.02 in isotropic files), in [0.01, 1].
double rgl_warp_alpha(const BrdfFunction& brdf);

/// The bytes of the .bsdf file of `brdf`. `description` is stored as the description field.
/// Throws InvalidArgument for options outside their range.
std::string rgl_bytes(const BrdfFunction& brdf, bool isotropic, const std::string& description,
                      const RglWriteOptions& options);
/// The same with rgl_default_options(isotropic).
std::string rgl_bytes(const BrdfFunction& brdf, bool isotropic, const std::string& description);

}  // namespace brdfmap
