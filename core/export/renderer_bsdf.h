// The BSDF each renderer evaluates for the stand-in file brdfmap writes for it, in the
// renderer's own terms (the formulas are stated in docs/exports.md):
//
//   f(k1, k2) = specular(k1, k2) + w_c diffuse_shape(k1, k2),
//
// where w_c is the diffuse weight the written colour gives: Mitsuba 3's roughplastic
// w = diffuse_reflectance / (1 - R_int), its principled w = base_color, pbrt-v4's coateddiffuse w = rho / (1 - rho R), MaterialX
// standard_surface w = base_color; conductors have no diffuse term. The colour a file writes is
// fitted through that formula (renderer_stand_in): w_c minimises the same cos-weighted relRMS
// against the reconstruction that the GGX stand-in minimises (ggx_approximation.h), over the
// weights a colour in [0, 1] can give, and the relRMS the file states is the renderer formula's.
#pragma once

#include <functional>
#include <optional>

#include "export/ggx_approximation.h"
#include "table/brdf_function.h"

namespace brdfmap {

class RendererBsdf final : public BrdfFunction {
 public:
  using Specular = std::function<Rgb(const Vec3& k1, const Vec3& k2)>;
  using Shape = std::function<double(const Vec3& k1, const Vec3& k2)>;
  /// The colour (in [0, 1]) whose diffuse weight is w: the inverse of the colour -> weight map.
  using ColourOfWeight = std::function<double(double w)>;

  /// `diffuse_shape` and `colour_of_weight` are empty for a conductor (no diffuse term).
  RendererBsdf(Specular specular, Shape diffuse_shape, const Rgb& diffuse_weight,
               ColourOfWeight colour_of_weight = {});

  /// Zero on or below the horizon.
  std::optional<Rgb> evaluate(const Vec3& k1, const Vec3& k2) const override;

  const Specular& specular() const { return specular_; }
  const Shape& diffuse_shape() const { return diffuse_shape_; }
  const Rgb& diffuse_weight() const { return diffuse_weight_; }
  const ColourOfWeight& colour_of_weight() const { return colour_of_weight_; }

 private:
  Specular specular_;
  Shape diffuse_shape_;
  Rgb diffuse_weight_;
  ColourOfWeight colour_of_weight_;
};

enum class RendererFamily { mitsuba, pbrt, materialx };

/// What one renderer's stand-in file writes beyond the GGX stand-in, and how well the renderer
/// renders it.
struct RendererStandIn {
  /// The written colour: Mitsuba's diffuse_reflectance, pbrt's coateddiffuse reflectance (the
  /// base), MaterialX's base_color. Unused for conductors.
  Rgb diffuse_parameter{0.0, 0.0, 0.0};
  /// relRMS (as GgxApproximation::rel_rms_cos) of the renderer's formula against the fit.
  double rel_rms_cos = 0.0;
};

/// The renderer's BSDF for the file written from `a` with colour `diffuse_parameter`.
RendererBsdf mitsuba_bsdf(const GgxApproximation& a, const Rgb& diffuse_reflectance);
RendererBsdf pbrt_bsdf(const GgxApproximation& a, const Rgb& base);
RendererBsdf materialx_bsdf(const GgxApproximation& a, const Rgb& base_color);
RendererBsdf renderer_bsdf(RendererFamily family, const GgxApproximation& a, const Rgb& diffuse_parameter);

/// True when the Mitsuba export of `a` is principled (an anisotropic diffuse stand-in).
bool mitsuba_is_principled(const GgxApproximation& a);

/// The colour fitted through the renderer's formula and that formula's relRMS.
RendererStandIn renderer_stand_in(const FittedBrdf& brdf, const GgxApproximation& a, RendererFamily family,
                                  const ApproximationGrid& grid = {});

}  // namespace brdfmap
