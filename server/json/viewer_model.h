// The fitted model in the form a client evaluates it (the web viewer's WebGL shader): per lobe
// the density sampled finely, <h.n> and the tabulated g(k) at the shadowing table's nodes, so
// a client reproduces FittedBrdf's value by interpolation alone, without quadrature.
#pragma once

#include <nlohmann/json.hpp>

namespace brdfmap {

class FittedBrdf;

/// Number of profile samples of an elliptical lobe (zeta_j = j / (n - 1), j = 0 .. n - 1).
inline constexpr int kViewerProfileSamples = 1024;
/// theta_h and phi_h nodes of the density grid of the other forms.
inline constexpr int kViewerGridTheta = 128;
inline constexpr int kViewerGridPhi = 128;

/// The document of GET /v1/fits/{id}/model (schema "brdfmap.viewer-model/1"):
///
///   { "schema", "rho_d": [3], "fresnel_r0": [3], "fresnel_rise": [3],
///     "lobes": [ { "form", "rho_s", "phi0", "alpha_x", "alpha_y", "mean_cosine",
///                  "min_half_vector_z",
///                  "density": { "kind": "profile", "samples": n, "values": [u(zeta_j)] }
///                          |  { "kind": "grid", "theta_nodes": nt, "phi_nodes": np,
///                               "values": [p(theta_i, phi_j)], row-major in theta },
///                  "shadowing": { "theta_nodes": 46, "phi_nodes": 48, "floor": f,
///                                 "values": [g(theta_i, phi_j)], row-major in theta } } ] }
///
/// Elliptical lobes: p(h) = rho_s u(zeta) / (pi a_x a_y (1 + s)^(3/2) cos^4 theta_h) with u
/// linear between the samples (the closed-form profile is sampled the same way). Other forms:
/// p at theta_i = pi/2 (i / (nt - 1))^2 (dense at the normal), phi_j = 2 pi j / np, bilinear
/// and periodic in phi. g: theta_i = pi/2 (1 - (1 - i / (n - 1))^2), phi_j = 2 pi j / np,
/// bilinear, never below `floor`. p is 0 where h.z < min_half_vector_z.
nlohmann::json viewer_model_json(const FittedBrdf& brdf);

}  // namespace brdfmap
