// Directional albedo of the fitted BRDF, per channel:
//
//   E_c(k1) = integral over the hemisphere of f_c(k1, k2) cos theta_o dw_o
//           = rho_d_c + integral over h of rho_c(k1, k2(h)) (k2.n) 4 (k1.h) dw_h
//
// with k2(h) = reflect(k1, h): the specular part is integrated over half vectors (dw_o =
// 4 (k1.h) dw_h), on the quadrature graded towards the pole (math/quadrature.h), because the
// lobe is sharp in h and smooth in nothing else. The Lambert part is exact. For an anisotropic
// fit E depends on phi_i too; the table holds its mean over `azimuths` equally spaced phi_i.
//
// The white-furnace bound: with F_c <= 1 (AmplitudeMode::bounded) every facet reflects at most
// what falls on it and Smith's masking G1 <= 1, so the specular albedo is at most 1 at every
// angle; a fit with a free amplitude can exceed it (a scaled table), which is reported, not
// an error. rho_d + specular can exceed 1 either way: the model adds the two terms without
// sharing energy between them.
#pragma once

#include <vector>

#include "model/fitted_brdf.h"

namespace brdfmap {

struct AlbedoOptions {
  int theta_count = 46;       ///< theta_i rows, equally spaced on [0, pi/2] (the last 1e-3 above the horizon)
  int azimuths = 8;           ///< phi_i samples averaged for an anisotropic fit (>= 1)
  int quadrature_theta = 128; ///< rings of the half-vector quadrature
  int quadrature_phi = 128;   ///< azimuths of the half-vector quadrature
};

struct AlbedoRow {
  double theta_i = 0.0;  ///< radians
  Rgb specular{0.0, 0.0, 0.0};
  Rgb total{0.0, 0.0, 0.0};  ///< rho_d + specular
};

/// E(theta_i) per channel. Throws InvalidArgument for counts below 2 (azimuths below 1).
std::vector<AlbedoRow> directional_albedo(const FittedBrdf& brdf, const AlbedoOptions& options = {});

/// The specular albedo at one light direction (k1.z > 0), by the same quadrature.
Rgb specular_albedo(const FittedBrdf& brdf, const Vec3& k1, int quadrature_theta = 128,
                    int quadrature_phi = 128);

/// The largest specular albedo of any channel and row.
double largest_specular_albedo(const std::vector<AlbedoRow>& rows);

}  // namespace brdfmap
