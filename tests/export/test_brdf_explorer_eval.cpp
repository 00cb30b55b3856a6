// The BRDF Explorer shaders' math, run: each fixture's shader, translated to C++ at build time
// (brdf_explorer_fixtures.cpp; syntax only), evaluated in a turned tangent frame and compared
// with FittedBrdf at random and near-specular direction pairs.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <random>
#include <string>
#include <utility>
#include <vector>

#include "brdf_explorer_fixtures.h"
#include "glsl_shim.h"
#include "model/fitted_brdf.h"

namespace brdfmap::test::glsl {
using BrdfShader = vec3 (*)(vec3, vec3, vec3, vec3, vec3);
#define float double
#include "brdf_explorer_shaders.inc"
#undef float
}  // namespace brdfmap::test::glsl

using namespace brdfmap;
namespace glsl = brdfmap::test::glsl;

namespace {

glsl::vec3 to_glsl(const Vec3& v) { return {v.x, v.y, v.z}; }

/// A right-handed frame turned away from the world axes: X tangent, Y = N x X, N normal.
struct Frame {
  Vec3 x, y, n;
  Vec3 world(const Vec3& local) const { return x * local.x + y * local.y + n * local.z; }
};

Frame turned_frame() {
  const Vec3 n = Vec3{0.3, -0.5, 0.8}.normalized();
  const Vec3 x = Vec3{1.0, 0.2, 0.0}.cross(n).normalized();
  return {x, n.cross(x), n};
}

}  // namespace

TEST_CASE("the BRDF Explorer shaders evaluate the fitted model", "[export][brdf-explorer][glsl]") {
  const auto fits = test::brdf_explorer_fits();
  REQUIRE(glsl::kShaders.size() == fits.size());
  const Frame frame = turned_frame();
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  for (std::size_t f = 0; f < fits.size(); ++f) {
    INFO(fits[f].name);
    REQUIRE(glsl::kShaders[f].first == fits[f].name);
    const FittedBrdf brdf(fits[f].parameters);
    bool tabulated = false;
    for (const DensityParameters& lobe : fits[f].parameters.lobes) {
      tabulated |= !(lobe.form == DensityForm::elliptical && lobe.profile == ProfileShape::student_t);
    }
    // The formula forms differ by the 9 printed digits only; tabulated mixtures also by the
    // tables' interpolation (1024 nodes here, 4096 over a wider span in core).
    // The closed form is a formula in the shader and a 4096-node table in core's fast path
    // (MicrofacetDensity::evaluate_fast): 1e-5.
    const double relative = tabulated ? 1e-3 : 1e-5;
    double worst = 0.0, peak = 0.0;
    std::vector<std::pair<Rgb, Rgb>> pairs;
    for (int n = 0; n < 4000; ++n) {
      const Vec3 k1 = direction_from_spherical(0.49 * kPi * unit(rng), kTwoPi * unit(rng));
      Vec3 k2;
      if (n % 2) {
        k2 = direction_from_spherical(0.49 * kPi * unit(rng), kTwoPi * unit(rng));
      } else {
        // Near the mirror direction, where the lobe is.
        const Vec3 mirror{-k1.x, -k1.y, k1.z};
        k2 = (mirror + Vec3{0.3 * (unit(rng) - 0.5), 0.3 * (unit(rng) - 0.5), 0.0}).normalized();
        if (k2.z <= 0.01) continue;
      }
      const glsl::vec3 shader = glsl::kShaders[f].second(
          to_glsl(frame.world(k1)), to_glsl(frame.world(k2)), to_glsl(frame.n), to_glsl(frame.x),
          to_glsl(frame.y));
      const Rgb expected = *brdf.evaluate(k1, k2);
      pairs.push_back({Rgb{shader.x, shader.y, shader.z}, expected});
      for (int c = 0; c < 3; ++c) peak = std::max(peak, expected[c]);
    }
    REQUIRE(pairs.size() > 3000);
    for (const auto& [shader, expected] : pairs) {
      for (int c = 0; c < 3; ++c) {
        // Relative to the value, or to the lobe's peak where the value is tiny (a tail).
        const double error = std::abs(shader[c] - expected[c]) / std::max(expected[c], 1e-3 * peak);
        worst = std::max(worst, error);
      }
    }
    CHECK(worst < relative);
  }
}

TEST_CASE("the translated shader can fail the comparison", "[export][brdf-explorer][glsl]") {
  // The same comparison against a different model: the check is not vacuous.
  const auto fits = test::brdf_explorer_fits();
  FitParameters other = fits[0].parameters;
  other.lobes[0].alpha_x *= 1.1;
  const FittedBrdf brdf(other);
  const Frame frame = turned_frame();
  const Vec3 k1 = direction_from_spherical(0.5, 0.3), k2 = direction_from_spherical(0.5, 0.3 + kPi);
  const glsl::vec3 shader = glsl::kShaders[0].second(to_glsl(frame.world(k1)), to_glsl(frame.world(k2)),
                                                     to_glsl(frame.n), to_glsl(frame.x), to_glsl(frame.y));
  CHECK(std::abs(shader.x - (*brdf.evaluate(k1, k2))[0]) > 1e-3 * shader.x);
}
