// MaterialX standard_surface as it evaluates the stand-in document (materialx_document), its
// specular layer over the base: GGX with roughness r^2 / aspect and r^2 aspect (aspect =
// sqrt(1 - anisotropy), the larger clamped to 1) turned by specular_rotation, the
// height-correlated masking G, and
//   metalness 1: f = D G F_cond(k1.h; n + i k) / (4 cos_i cos_o), (n, k) the artistic IOR of
//                reflectivity base_color (clamped to 0.99) and edge colour 1 (Gulbrandsen 2014);
//   metalness 0: f = D G F(k1.h; specular_IOR) / (4 cos_i cos_o)
//                    + base_color (1 - E(cos_o)) / pi,
// E the specular layer's directional albedo towards the viewer (the layer's throughput;
// renderer_microfacet.h). The GLSL generator's energy compensation is left out.
#include <algorithm>
#include <cmath>
#include <memory>

#include "export/renderer_bsdf.h"
#include "export/renderer_material.h"
#include "export/renderer_microfacet.h"

namespace brdfmap {

RendererBsdf materialx_bsdf(const GgxApproximation& a, const Rgb& base_color) {
  const GgxParameters& g = a.ggx;
  // The roughness and anisotropy materialx_document writes, read back as standard_surface does.
  const double roughness = std::pow(g.alpha_x * g.alpha_y, 0.25);
  const double anisotropy = std::clamp(1.0 - g.alpha_y / g.alpha_x, 0.0, 0.98);
  const double aspect = std::sqrt(1.0 - anisotropy);
  const double alpha_x = std::clamp(roughness * roughness / aspect, 1e-6, 1.0);
  const double alpha_y = std::clamp(roughness * roughness * aspect, 1e-6, 1.0);
  const GgxMicrofacets lobe(alpha_x, alpha_y, wrap_angle(g.tangent_angle, kPi));
  if (renderer_material(g) == RendererMaterial::conductor) {
    Rgb n{}, k{};
    for (int c = 0; c < 3; ++c) {
      const double r = std::clamp(g.r0[c], 0.0, 0.99);
      n[c] = (1.0 - r) / (1.0 + r);
      k[c] = std::sqrt(std::max(0.0, ((n[c] + 1.0) * (n[c] + 1.0) * r - (n[c] - 1.0) * (n[c] - 1.0)) / (1.0 - r)));
    }
    auto specular = [lobe, n, k](const Vec3& k1, const Vec3& k2) {
      const Vec3 h = half_vector(k1, k2);
      const double common = lobe.reflection(k1, k2, true);
      return Rgb{common * conductor_fresnel(k1.dot(h), n[0], k[0]), common * conductor_fresnel(k1.dot(h), n[1], k[1]),
                 common * conductor_fresnel(k1.dot(h), n[2], k[2])};
    };
    return RendererBsdf(specular, {}, {0.0, 0.0, 0.0});
  }
  const double eta = coat_ior(g);
  const double average_alpha = std::sqrt(alpha_x * alpha_y);
  auto albedo = std::make_shared<MuTable>(32, [&](double mu) { return dielectric_specular_albedo(mu, average_alpha, eta); });
  auto specular = [lobe, eta](const Vec3& k1, const Vec3& k2) {
    const Vec3 h = half_vector(k1, k2);
    const double v = lobe.reflection(k1, k2, true) * dielectric_fresnel(k2.dot(h), eta);
    return Rgb{v, v, v};
  };
  auto shape = [albedo](const Vec3&, const Vec3& k2) { return (1.0 - (*albedo)(k2.z)) / kPi; };
  return RendererBsdf(specular, shape, base_color, [](double w) { return w; });
}

}  // namespace brdfmap
