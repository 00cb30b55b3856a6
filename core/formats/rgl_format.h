// RGL material database .bsdf files (Dupuy and Jakob 2018, "An Adaptive Parameterization for
// Efficient Material Acquisition and Rendering"), the measured materials Mitsuba 3's
// `measured` plugin and pbrt-v4's `measured` material render. docs/formats.md, "RGL tensor
// files", says the same in prose.
//
// The file is a tensor file (formats/tensor_file.h) with these fields (float32 unless said):
//   description  uint8 [n]                text
//   theta_i      [n_theta]                incident elevations (radians, increasing)
//   phi_i        [n_phi]                  incident azimuths; n_phi <= 2 means isotropic
//   ndf          [n_phi_m, n_theta_m]     microfacet density D over u_m
//   sigma        [n_phi_s, n_theta_s]     projected area sigma over u_i
//   vndf         [n_phi, n_theta, ny_v, nx_v]   the warp from the unit square to u_m
//   luminance    [n_phi, n_theta, ny, nx]        the sampling density (rendering only)
//   rgb          [n_phi, n_theta, 3, ny, nx]     values (RGB files), or
//   spectra + wavelengths [n_phi, n_theta, n_lambda, ny, nx] and [n_lambda] (spectral files)
//   jacobian     uint8 [1]                1: values are divided by the warp's Jacobian
//   valid        uint8 [ny * nx]          optional, not used (the renderers ignore it too)
// with u = sqrt(2 theta / pi) for an elevation and u = (phi + pi) / (2 pi) for an azimuth;
// for isotropic files the half vector's azimuth is taken relative to phi_i.
//
// Evaluation, as both renderers do it: for directions k_i (the tabulated one) and k_o, the
// half vector m gives u_m; the vndf warp, parameterised by (phi_i, theta_i), inverted at u_m
// gives the point s of the value grid; the value v(s; phi_i, theta_i, channel) is bilinear in
// s and linear between parameter nodes (formats/rgl_warp.h). With jacobian = 1,
//   f_r(k_i, k_o) = v * D(u_m) / (4 sigma(u_i) cos theta_o),
// otherwise f_r = v / cos theta_o. Files reduced by symmetry (anisotropic with phi_i spanning
// pi or pi/2) are evaluated on the folded directions, as Mitsuba does.
//
// Reading as a table: one sample per node of the value grid and per (theta_i, phi_i) node,
// at the outgoing direction that node stands for (the vndf warp's image of it, mirrored about
// the half vector); nodes whose outgoing direction is below the horizon are left out (their
// count: metadata "below_horizon_nodes"). A theta_i slice whose values repeat the previous
// slice exactly is padding (the database fills theta_i = 90 deg with a copy of the last
// measured slice): its samples are read as missing ("padded_theta_i_slices"). Spectral files
// are reduced to linear sRGB with formats/spectral_to_rgb.h over their bands within
// 360-830 nm. Negative values (the database's fits below zero) are kept, as for the other
// formats' detector negatives.
//
// Validation: every field the renderers read is present with the type and shape above, the
// value grid square (ny = nx) and the luminance grid of its size, as both renderers require,
// every value finite, theta_i and phi_i strictly increasing, ndf, sigma, vndf and luminance
// non-negative, theta_i within [0, pi/2]. Errors name the file and the field.
#pragma once

#include <string>
#include <string_view>
#include <vector>

#include "formats/rgl_warp.h"
#include "math/conventions.h"
#include "table/brdf_table.h"

namespace brdfmap {

/// A parsed and validated RGL material, evaluable at any pair of directions.
struct RglMaterial {
  std::string description;
  std::vector<double> theta_i;
  std::vector<double> phi_i;
  bool isotropic = true;
  bool jacobian = true;
  /// Symmetry reduction of an anisotropic file: 1 (none), 2 or 4.
  int reduction = 1;
  /// Wavelengths (nm) of a spectral file; empty for an RGB file.
  std::vector<double> wavelengths;
  /// Value-grid nodes (nx fastest) of the spectra/rgb field.
  std::size_t nx = 0, ny = 0;
  ParametricWarp2D ndf, sigma, vndf, luminance, values;
  /// The stored values, [n_phi, n_theta, channels, ny, nx] (node_value reads them).
  std::vector<double> stored_values;
  /// The third parameter of `values`: 0, 1, 2 (RGB) or the wavelengths.
  std::vector<double> channel_parameter;
  /// Spectral files: weights from the kept bands to linear sRGB (rows R, G, B; one column per
  /// channel_parameter entry, zero for bands outside 360-830 nm).
  std::vector<std::vector<double>> rgb_weights;

  /// The value of one channel (a channel_parameter entry's index) at node (ix, iy) of slice
  /// (i_phi, i_theta): the stored number, before the Jacobian.
  double node_value(std::size_t i_phi, std::size_t i_theta, std::size_t channel, std::size_t ix,
                    std::size_t iy) const;

  /// f_r(k_i, k_o) in linear sRGB (1/sr), evaluated as the renderers do (header comment),
  /// with negative channel values clamped to 0 as pbrt-v4 does. 0 below either horizon.
  Rgb evaluate(const Vec3& k_i, const Vec3& k_o) const;
};

/// Parses and validates a .bsdf file held in memory. Throws FormatError naming `source_name`.
RglMaterial parse_rgl_material(std::string_view data, const std::string& source_name);

/// The samples of a .bsdf file (header comment). Throws FormatError.
BrdfTable read_rgl_table(std::string_view data, const std::string& source_name);

/// The unit coordinates of an elevation and an azimuth in the RGL parameterisation.
double rgl_u_from_theta(double theta);
double rgl_u_from_phi(double phi);
double rgl_theta_from_u(double u);
double rgl_phi_from_u(double u);

}  // namespace brdfmap
