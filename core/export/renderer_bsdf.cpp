#include "export/renderer_bsdf.h"

#include <algorithm>
#include <cmath>
#include <utility>

#include "export/renderer_material.h"
#include "math/errors.h"

namespace brdfmap {

RendererBsdf::RendererBsdf(Specular specular, Shape diffuse_shape, const Rgb& diffuse_weight,
                           ColourOfWeight colour_of_weight)
    : specular_(std::move(specular)),
      diffuse_shape_(std::move(diffuse_shape)),
      diffuse_weight_(diffuse_weight),
      colour_of_weight_(std::move(colour_of_weight)) {}

std::optional<Rgb> RendererBsdf::evaluate(const Vec3& k1, const Vec3& k2) const {
  if (k1.z <= 0.0 || k2.z <= 0.0) return Rgb{0.0, 0.0, 0.0};
  Rgb value = specular_(k1, k2);
  if (diffuse_shape_) {
    const double shape = diffuse_shape_(k1, k2);
    for (int c = 0; c < 3; ++c) value[c] += diffuse_weight_[c] * shape;
  }
  return value;
}

RendererBsdf renderer_bsdf(RendererFamily family, const GgxApproximation& a, const Rgb& diffuse_parameter) {
  switch (family) {
    case RendererFamily::mitsuba: return mitsuba_bsdf(a, diffuse_parameter);
    case RendererFamily::pbrt: return pbrt_bsdf(a, diffuse_parameter);
    case RendererFamily::materialx: return materialx_bsdf(a, diffuse_parameter);
  }
  throw InvalidArgument("unknown renderer family");
}

RendererStandIn renderer_stand_in(const FittedBrdf& brdf, const GgxApproximation& a, RendererFamily family,
                                  const ApproximationGrid& grid) {
  RendererStandIn out;
  out.diffuse_parameter = a.ggx.rho_d;
  const RendererBsdf full = renderer_bsdf(family, a, {1.0, 1.0, 1.0});
  if (full.diffuse_shape()) {
    // The weight of a colour of 1 bounds the weights (the weight grows with the colour).
    const Rgb weight = fit_diffuse_weights(brdf, full.specular(), full.diffuse_shape(), full.diffuse_weight(), grid);
    for (int c = 0; c < 3; ++c) out.diffuse_parameter[c] = std::clamp(full.colour_of_weight()(weight[c]), 0.0, 1.0);
  } else {
    out.diffuse_parameter = {0.0, 0.0, 0.0};
  }
  out.rel_rms_cos = approximation_error(brdf, renderer_bsdf(family, a, out.diffuse_parameter), grid);
  return out;
}

}  // namespace brdfmap
