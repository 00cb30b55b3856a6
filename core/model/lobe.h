// One specular lobe of the fitted model (docs/method.md eq. 1): the microfacet density p(h)
// (microfacet_density.h), its normalisers g(k) and <h.n> (shadowing_table.h), and the lobe
// factor
//
//   K(k1, k2) = p(h) <h.n> / (4 g(k1) g(k2)),   f_c = rho_d_c / pi + F_c(k1.h) K,
//
// with its inverse 4 g(k1) g(k2) / <h.n>, which turns a specular value over F back into p(h)
// (the fitter's density estimate). K and its inverse are written here and nowhere else in C++:
// FittedBrdf, the fitter, the GGX refinement and the distribution view go through them (the
// shaders of core/export and the web viewer are tested against FittedBrdf sample by sample).
// K is split as p (<h.n> / (4 g(k_a))) / g(k_b) so that a caller holding one direction fixed
// computes its part once; g is the caller's (from the table, the closed form or by quadrature).
#pragma once

#include "model/microfacet_density.h"
#include "model/model_parameters.h"
#include "model/shadowing_table.h"

namespace brdfmap {

class Lobe {
 public:
  /// Builds the density and its normalisers. Throws InvalidArgument for an invalid density.
  explicit Lobe(const DensityParameters& parameters, const ShadowingResolution& resolution = {})
      : density_(parameters), shadowing_(density_, resolution) {}

  const MicrofacetDensity& density() const { return density_; }
  const ShadowingTable& shadowing() const { return shadowing_; }
  /// False for a density without mass (all weights zero): such a lobe has K = 0.
  bool has_mass() const { return shadowing_.mean_cosine() > 0.0; }

  /// <h.n> / (4 g(k_a)): the part of K that depends on one direction, from its g.
  double direction_factor(double g_a) const { return shadowing_.mean_cosine() / (4.0 * g_a); }
  /// K from p(h), direction_factor(g(k_a)) and g(k_b) of the other direction (K is reciprocal:
  /// either direction may be k_a).
  static double factor(double p, double direction_factor_a, double g_b) { return p * direction_factor_a / g_b; }
  /// 4 g(k1) g(k2) / <h.n>: K's inverse factor (a specular value over F times it is p(h)).
  double inverse_factor(double g1, double g2) const { return 4.0 * g1 * g2 / shadowing_.mean_cosine(); }
  /// K from p(h) and inverse_factor() (for a caller that needs the inverse anyway).
  static double factor_from_inverse(double p, double inverse) { return p / inverse; }

 private:
  MicrofacetDensity density_;
  ShadowingTable shadowing_;
};

}  // namespace brdfmap
