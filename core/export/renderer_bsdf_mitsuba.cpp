// Mitsuba 3's roughconductor, roughplastic and principled as they evaluate the stand-in file
// (mitsuba_material): GGX with the separable Smith masking G1(k1) G1(k2);
//   roughconductor: f = D G1 G1 F_cond(k1.h; 1 + i k) / (4 cos_i cos_o);
//   roughplastic:   f = D G1 G1 F(k1.h; eta) / (4 cos_i cos_o)
//                       + rho / (1 - R_int) T(cos_i) T(cos_o) / (pi eta^2),
// T the rough-interface transmittance tabulated at 64 cosines (renderer_microfacet.h) and
// R_int its cosine-averaged internal reflectance (eta -> 1 / eta), roughplastic's default
// (nonlinear = false);
//   principled (metallic 0, no specular transmission, tint, sheen or clearcoat; roughness r and
//   anisotropic an as written, alpha = max(0.001, r^2 / aspect), max(0.001, r^2 aspect),
//   aspect = sqrt(1 - 0.9 an)):
//                   f = D G1 G1 F(k1.h; eta) / (4 cos_i cos_o)
//                       + base_color / pi [(1 - F_i / 2)(1 - F_o / 2) + R_r (F_o + F_i + F_o F_i (R_r - 1))],
//   F_x = (1 - cos theta_x)^5, R_r = 2 r (h.k2)^2 (Disney's diffuse with its retro-reflection).
#include <algorithm>
#include <cmath>
#include <memory>

#include "export/renderer_bsdf.h"
#include "export/renderer_material.h"
#include "export/renderer_microfacet.h"

namespace brdfmap {

namespace {

RendererBsdf mitsuba_principled_bsdf(const GgxApproximation& a, const Rgb& base_color) {
  const GgxParameters& g = a.ggx;
  // The roughness and anisotropic mitsuba_material writes, read back as principled does.
  const double roughness = std::pow(g.alpha_x * g.alpha_y, 0.25);
  const double anisotropic = std::clamp((1.0 - g.alpha_y / g.alpha_x) / 0.9, 0.0, 1.0);
  const double aspect = std::sqrt(1.0 - 0.9 * anisotropic);
  const GgxMicrofacets lobe(std::max(0.001, roughness * roughness / aspect),
                            std::max(0.001, roughness * roughness * aspect), g.tangent_angle);
  const double eta = coat_ior(g);
  auto specular = [lobe, eta](const Vec3& k1, const Vec3& k2) {
    const Vec3 h = half_vector(k1, k2);
    const double v = lobe.reflection(k1, k2, false) * dielectric_fresnel(k1.dot(h), eta);
    return Rgb{v, v, v};
  };
  auto shape = [roughness](const Vec3& k1, const Vec3& k2) {
    auto weight = [](double c) { return std::pow(std::clamp(1.0 - c, 0.0, 1.0), 5.0); };
    const double f_i = weight(k1.z), f_o = weight(k2.z);
    const double cos_d = half_vector(k1, k2).dot(k2);
    const double retro = 2.0 * roughness * cos_d * cos_d;
    return ((1.0 - 0.5 * f_i) * (1.0 - 0.5 * f_o) + retro * (f_o + f_i + f_o * f_i * (retro - 1.0))) / kPi;
  };
  return RendererBsdf(specular, shape, base_color, [](double w) { return w; });
}

}  // namespace

bool mitsuba_is_principled(const GgxApproximation& a) {
  return renderer_material(a.ggx) != RendererMaterial::conductor && !a.isotropic;
}

RendererBsdf mitsuba_bsdf(const GgxApproximation& a, const Rgb& diffuse_reflectance) {
  const GgxParameters& g = a.ggx;
  if (mitsuba_is_principled(a)) return mitsuba_principled_bsdf(a, diffuse_reflectance);
  const GgxMicrofacets lobe(g.alpha_x, g.alpha_y, g.tangent_angle);
  if (renderer_material(g) == RendererMaterial::conductor) {
    const Rgb k = conductor_k(g.r0);
    auto specular = [lobe, k](const Vec3& k1, const Vec3& k2) {
      const Vec3 h = half_vector(k1, k2);
      const double common = lobe.reflection(k1, k2, false);
      return Rgb{common * conductor_fresnel(k1.dot(h), 1.0, k[0]), common * conductor_fresnel(k1.dot(h), 1.0, k[1]),
                 common * conductor_fresnel(k1.dot(h), 1.0, k[2])};
    };
    return RendererBsdf(specular, {}, {0.0, 0.0, 0.0});
  }
  const double eta = coat_ior(g);
  const double alpha = g.alpha_x;
  auto transmittance = std::make_shared<MuTable>(64, [&](double mu) { return rough_transmittance(mu, alpha, eta); });
  const double internal = rough_reflectance_average(alpha, 1.0 / eta);
  auto specular = [lobe, eta](const Vec3& k1, const Vec3& k2) {
    const Vec3 h = half_vector(k1, k2);
    const double v = lobe.reflection(k1, k2, false) * dielectric_fresnel(k1.dot(h), eta);
    return Rgb{v, v, v};
  };
  auto shape = [transmittance, eta](const Vec3& k1, const Vec3& k2) {
    return (*transmittance)(k1.z) * (*transmittance)(k2.z) / (kPi * eta * eta);
  };
  Rgb weight{};
  for (int c = 0; c < 3; ++c) weight[c] = diffuse_reflectance[c] / (1.0 - internal);
  return RendererBsdf(specular, shape, weight, [internal](double w) { return w * (1.0 - internal); });
}

}  // namespace brdfmap
