// Mitsuba 3's roughconductor and roughplastic as they evaluate the stand-in file
// (mitsuba_material): GGX with the separable Smith masking G1(k1) G1(k2);
//   roughconductor: f = D G1 G1 F_cond(k1.h; 1 + i k) / (4 cos_i cos_o);
//   roughplastic:   f = D G1 G1 F(k1.h; eta) / (4 cos_i cos_o)
//                       + rho / (1 - R_int) T(cos_i) T(cos_o) / (pi eta^2),
// T the rough-interface transmittance tabulated at 64 cosines (renderer_microfacet.h) and
// R_int its cosine-averaged internal reflectance (eta -> 1 / eta), roughplastic's default
// (nonlinear = false).
#include <memory>

#include "export/renderer_bsdf.h"
#include "export/renderer_material.h"
#include "export/renderer_microfacet.h"
#include "math/errors.h"

namespace brdfmap {

bool mitsuba_is_principled(const GgxApproximation& a) {
  return renderer_material(a.ggx) != RendererMaterial::conductor && !a.isotropic;
}

RendererBsdf mitsuba_bsdf(const GgxApproximation& a, const Rgb& diffuse_reflectance) {
  const GgxParameters& g = a.ggx;
  if (mitsuba_is_principled(a)) {
    throw InvalidArgument("Mitsuba's principled stand-in is not evaluated (anisotropic diffuse stand-in)");
  }
  const GgxMicrofacets lobe(g.alpha_x, g.alpha_y, g.tangent_angle);
  if (renderer_material(g) == RendererMaterial::conductor) {
    const Rgb k = conductor_k(g.r0);
    auto specular = [lobe, k](const Vec3& k1, const Vec3& k2) {
      const Vec3 h = half_vector(k1, k2);
      const double common = lobe.distribution(h) * lobe.masking(k1) * lobe.masking(k2) / (4.0 * k1.z * k2.z);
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
    const double v = lobe.distribution(h) * lobe.masking(k1) * lobe.masking(k2) * dielectric_fresnel(k1.dot(h), eta) /
                     (4.0 * k1.z * k2.z);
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
