// The fitted model in the form a client evaluates it (the web viewer's WebGL shader): per lobe
// the density sampled finely, <h.n> and the tabulated g(k) at the shadowing table's nodes, so
// a client reproduces FittedBrdf's value by interpolation alone, without quadrature.
#pragma once

#include <nlohmann/json.hpp>

namespace brdfmap {

class FittedBrdf;

/// Number of profile samples of an elliptical lobe (zeta_j = j / (n - 1), j = 0 .. n - 1).
inline constexpr int kViewerProfileSamples = 1024;
/// Samples of each factor u, v of the other (product) forms.
inline constexpr int kViewerFactorSamples = 2048;

/// The document of GET /v1/fits/{id}/model (schema "brdfmap.viewer-model/1"):
///
///   { "schema", "rho_d": [3], "fresnel_r0": [3], "fresnel_rise": [3], "fresnel_exponent": n,
///     "lobes": [ { "form", "rho_s", "phi0", "alpha_x", "alpha_y", "mean_cosine",
///                  "min_half_vector_z",
///                  "density": { "kind": "profile", "samples": n, "values": [u(zeta_j)] }
///                          |  { "kind": "product", "coordinates": "angles|disk|slope",
///                               "samples": n, "u": FACTOR, "v": FACTOR },
///                  "shadowing": { "theta_nodes": 46, "phi_nodes": 48, "floor": f,
///                                 "values": [g(theta_i, phi_j)], row-major in theta } } ] }
///
/// Elliptical lobes: p(h) = rho_s u(zeta) / (pi a_x a_y (1 + s)^(3/2) cos^4 theta_h) with u
/// linear between the samples (the closed-form profile is sampled the same way). The other
/// forms are p = rho_s u(a) v(b) (slope: divided by cos^3 theta_h) over their coordinates
/// (a, b): angles (theta_h, phi_h), disk (sin theta_h (cos, sin)(phi_h - phi0)) or slope
/// (tan theta_h (cos, sin)(phi_h - phi0)); FACTOR = { "lo", "hi", "period", "values" } holds
/// the factor at lo + (hi - lo) j / (n - 1), linear between, 0 outside [lo, hi] unless period
/// > 0 (then [lo, hi] = [0, period] and the argument is wrapped into it). g: theta_i = pi/2 (1 - (1 - i / (n - 1))^2), phi_j = 2 pi j / np,
/// bilinear, never below `floor`. p is 0 where h.z < min_half_vector_z.
nlohmann::json viewer_model_json(const FittedBrdf& brdf);

}  // namespace brdfmap
