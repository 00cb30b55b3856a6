#include <catch2/catch.hpp>

#include <cmath>

#include "export/fit_export.h"
#include "export/ggx_approximation.h"
#include "export/renderer_material.h"
#include "export_test_support.h"
#include "math/errors.h"

using namespace brdfmap;

TEST_CASE("the stand-in recovers an anisotropic lobe's axes, rotation and colours", "[export]") {
  const FitParameters parameters =
      test::model_with(test::ggx_profile_lobe(0.3, 0.12, 0.35), {0.2, 0.1, 0.05}, {0.9, 0.6, 0.3});
  const FittedBrdf brdf(parameters);
  const GgxApproximation a = fit_ggx_approximation(brdf);
  CHECK_FALSE(a.isotropic);
  // The mixture only approximates 1 - zeta^2, so the axes may move a little.
  CHECK(a.ggx.alpha_x == Approx(0.3).epsilon(0.1));
  CHECK(a.ggx.alpha_y == Approx(0.12).epsilon(0.1));
  CHECK(a.ggx.tangent_angle == Approx(0.35).margin(0.03));
  for (int c = 0; c < 3; ++c) CHECK(a.ggx.rho_d[c] == Approx(parameters.rho_d[c]).margin(0.03));
  CHECK(a.ggx.r0[0] > a.ggx.r0[1]);
  CHECK(a.ggx.r0[1] > a.ggx.r0[2]);
  CHECK(a.rel_rms_cos < 0.1);
  // The reported error is the error of the stated parameters, recomputed independently.
  CHECK(approximation_error(brdf, AnisotropicGgx(a.ggx)) == Approx(a.rel_rms_cos).epsilon(1e-6));
}

TEST_CASE("an isotropic fit gets an isotropic stand-in and a roughplastic", "[export]") {
  const FittedBrdf brdf(
      test::model_with(test::elliptical_lobe(0.15, 0.15, 0.0), {0.4, 0.3, 0.2}, {0.04, 0.04, 0.04}));
  const GgxApproximation a = fit_ggx_approximation(brdf);
  CHECK(a.isotropic);
  CHECK(a.ggx.alpha_x == a.ggx.alpha_y);
  CHECK(a.ggx.tangent_angle == 0.0);
  CHECK(renderer_material(a.ggx) == RendererMaterial::coated_diffuse);
  const std::string mitsuba = mitsuba_material(a, "fit.json");
  CHECK(mitsuba.find("type=\"roughplastic\"") != std::string::npos);
  CHECK(mitsuba.find("relRMS") != std::string::npos);
  const std::string pbrt = pbrt_material(a, "fit.json");
  CHECK(pbrt.find("\"coateddiffuse\"") != std::string::npos);
  CHECK(pbrt.find("\"bool remaproughness\" [ false ]") != std::string::npos);
  // IOR 1.5 <-> r0 0.04.
  CHECK(coat_ior(a.ggx) == Approx(1.5).epsilon(0.15));
}

TEST_CASE("a metal is a conductor whose k reproduces r0", "[export]") {
  const FittedBrdf brdf(
      test::model_with(test::elliptical_lobe(0.2, 0.08, 0.0), {0.0, 0.0, 0.0}, {0.95, 0.64, 0.54}));
  const GgxApproximation a = fit_ggx_approximation(brdf);
  REQUIRE(renderer_material(a.ggx) == RendererMaterial::conductor);
  const std::string mitsuba = mitsuba_material(a, "fit.json");
  CHECK(mitsuba.find("type=\"roughconductor\"") != std::string::npos);
  CHECK(mitsuba.find("name=\"alpha_u\"") != std::string::npos);
  const std::string materialx = materialx_document(a, "fit.json");
  CHECK(materialx.find("<standard_surface") != std::string::npos);
  CHECK(materialx.find("name=\"metalness\" type=\"float\" value=\"1\"") != std::string::npos);
  const ExportOutput out = export_fit(brdf, ExportTarget::pbrt, "fit.json");
  CHECK(out.bytes.find("\"conductor\"") != std::string::npos);
  REQUIRE_FALSE(out.notes.empty());
  CHECK(out.notes.front().find("relRMS") != std::string::npos);
}

TEST_CASE("the three stand-ins from one fit are the exports one by one", "[export]") {
  const FittedBrdf brdf(
      test::model_with(test::elliptical_lobe(0.2, 0.08, 0.3), {0.1, 0.1, 0.1}, {0.04, 0.04, 0.04}));
  const auto all = stand_in_exports(brdf, "fit.json");
  REQUIRE(all.size() == 3);
  for (const auto& [target, output] : all) {
    INFO(to_string(target));
    CHECK(is_stand_in(target));
    const ExportOutput single = export_fit(brdf, target, "fit.json");
    CHECK(output.bytes == single.bytes);
    CHECK(output.notes == single.notes);
    CHECK(output.extension == single.extension);
  }
  CHECK(all[0].first == ExportTarget::mitsuba);
  CHECK_FALSE(is_stand_in(ExportTarget::merl));
  CHECK_FALSE(is_stand_in(ExportTarget::brdf_explorer));
}

TEST_CASE("export names are checked", "[export]") {
  CHECK(parse_export_target("materialx") == ExportTarget::materialx);
  CHECK_THROWS_AS(parse_export_target("blender"), InvalidArgument);
  CHECK_THROWS_WITH(parse_export_target(""), Catch::Contains("mitsuba, pbrt"));
}

TEST_CASE("a metal with a little diffuse is still a conductor, and says what it drops", "[export]") {
  GgxApproximation a;
  a.ggx.r0 = {0.95, 0.64, 0.54};
  a.ggx.rho_d = {0.02, 0.02, 0.02};
  CHECK(renderer_material(a.ggx) == RendererMaterial::conductor);
  CHECK(pbrt_material(a, "fit.json").find("diffuse term (rho_d up to 0.02) is left out") != std::string::npos);
  a.ggx.r0 = {0.04, 0.04, 0.04};
  CHECK(renderer_material(a.ggx) == RendererMaterial::coated_diffuse);
}

TEST_CASE("a fit refined as GGX with Schlick's amplitude is its own stand-in", "[export]") {
  // The model of an analytic GGX (what the GGX refinement returns for one), axes turned by 0.35.
  GgxParameters truth;
  truth.alpha_x = 0.3;
  truth.alpha_y = 0.12;
  truth.tangent_angle = 0.35;
  truth.r0 = {0.9, 0.6, 0.3};
  truth.rho_d = {0.2, 0.1, 0.05};
  const FittedBrdf brdf(model_of_ggx(truth));
  const GgxApproximation a = fit_ggx_approximation(brdf);
  CHECK_FALSE(a.isotropic);
  CHECK(a.ggx.alpha_x == Approx(0.3).epsilon(1e-14));
  CHECK(a.ggx.alpha_y == Approx(0.12).epsilon(1e-14));
  CHECK(a.ggx.tangent_angle == Approx(0.35).epsilon(1e-14));
  for (int c = 0; c < 3; ++c) {
    CHECK(a.ggx.r0[c] == Approx(truth.r0[c]).epsilon(1e-12));
    CHECK(a.ggx.rho_d[c] == Approx(truth.rho_d[c]).epsilon(1e-12));
  }
  CHECK(a.rel_rms_cos < 1e-13);
  CHECK(approximation_error(brdf, AnisotropicGgx(truth)) < 1e-13);
  // Axes given the other way round are turned by 90 degrees (alpha_x the larger, as renderers take it).
  std::swap(truth.alpha_x, truth.alpha_y);
  const GgxApproximation turned = fit_ggx_approximation(FittedBrdf(model_of_ggx(truth)));
  CHECK(turned.ggx.alpha_x == Approx(0.3).epsilon(1e-14));
  CHECK(turned.ggx.tangent_angle == Approx(0.35 + kHalfPi - kPi).epsilon(1e-13));
}
