// pbrt-v4's conductor and coateddiffuse as they evaluate the stand-in file (pbrt_material):
// Trowbridge-Reitz with the height-correlated masking G = 1 / (1 + Lambda(k1) + Lambda(k2));
//   conductor:     f = D G F_cond(k1.h; 1 + i k) / (4 cos_i cos_o), k = 2 sqrt(r / (1 - r)),
//                  r the reflectance clamped to 0.9999 (as pbrt derives it);
//   coateddiffuse: f = D G F(k1.h; eta) / (4 cos_i cos_o)                (the coat's reflection)
//                      + rho / (1 - rho R) T(cos_i) T(cos_o) e(cos_i) e(cos_o) / (pi eta^2),
// e(mu) = exp(-thickness / mu') the layer's transmission along the refracted cosine mu', T the
// coat's transmittance (renderer_microfacet.h, rough_transmittance) and R as in
// coated_diffuse_albedo. pbrt evaluates the layers by a random walk; this closed form is its
// deterministic approximation (its accuracy against a simulated walk: docs/exports.md).
#include <cmath>
#include <memory>

#include "export/renderer_bsdf.h"
#include "export/renderer_material.h"
#include "export/renderer_microfacet.h"

namespace brdfmap {

RendererBsdf pbrt_bsdf(const GgxApproximation& a, const Rgb& base) {
  const GgxParameters& g = a.ggx;
  const GgxMicrofacets lobe(g.alpha_x, g.alpha_y, g.tangent_angle);
  if (renderer_material(g) == RendererMaterial::conductor) {
    Rgb k{};
    for (int c = 0; c < 3; ++c) {
      const double r = std::clamp(g.r0[c], 0.0, 0.9999);
      k[c] = 2.0 * std::sqrt(r) / std::sqrt(1.0 - r);
    }
    auto specular = [lobe, k](const Vec3& k1, const Vec3& k2) {
      const Vec3 h = half_vector(k1, k2);
      const double common = lobe.reflection(k1, k2, true);
      return Rgb{common * conductor_fresnel(k1.dot(h), 1.0, k[0]), common * conductor_fresnel(k1.dot(h), 1.0, k[1]),
                 common * conductor_fresnel(k1.dot(h), 1.0, k[2])};
    };
    return RendererBsdf(specular, {}, {0.0, 0.0, 0.0});
  }
  const double eta = coat_ior(g);
  const double thickness = kPbrtCoatThickness;
  const double alpha = std::sqrt(g.alpha_x * g.alpha_y);
  auto through = std::make_shared<MuTable>(64, [&](double mu) {
    const double inside = std::sqrt(std::max(1e-12, 1.0 - (1.0 - mu * mu) / (eta * eta)));
    return rough_transmittance(mu, alpha, eta) * std::exp(-thickness / inside);
  });
  const double returning = coat_internal_reflectance(eta, thickness);
  auto specular = [lobe, eta](const Vec3& k1, const Vec3& k2) {
    const Vec3 h = half_vector(k1, k2);
    const double v = lobe.reflection(k1, k2, true) * dielectric_fresnel(k1.dot(h), eta);
    return Rgb{v, v, v};
  };
  auto shape = [through, eta](const Vec3& k1, const Vec3& k2) {
    return (*through)(k1.z) * (*through)(k2.z) / (kPi * eta * eta);
  };
  Rgb weight{};
  for (int c = 0; c < 3; ++c) weight[c] = base[c] / (1.0 - base[c] * returning);
  return RendererBsdf(specular, shape, weight, [returning](double w) { return w / (1.0 + w * returning); });
}

}  // namespace brdfmap
