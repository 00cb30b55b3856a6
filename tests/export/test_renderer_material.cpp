// The renderer materials of the GGX stand-in (core/export/renderer_material.h) as each
// renderer reads them: Mitsuba 3's parser, MaterialX's standard_surface rotation, pbrt-v4's
// layered coateddiffuse (simulated here independently of the export's closed form), and the
// choice between conductor and coated diffuse.
#include <catch2/catch.hpp>

#include <cmath>
#include <random>
#include <sstream>

#include "export/fit_export.h"
#include "export/renderer_material.h"
#include "export_test_support.h"

using namespace brdfmap;
using Catch::Matchers::Contains;

namespace {

GgxApproximation stand_in(const Rgb& rho_d, const Rgb& r0, double alpha_x, double alpha_y,
                          double tangent_angle) {
  GgxApproximation a;
  a.ggx.rho_d = rho_d;
  a.ggx.r0 = r0;
  a.ggx.alpha_x = alpha_x;
  a.ggx.alpha_y = alpha_y;
  a.ggx.tangent_angle = tangent_angle;
  a.isotropic = alpha_x == alpha_y;
  return a;
}

/// The numbers after `"TYPE NAME" [` in a pbrt parameter list.
std::vector<double> pbrt_values(const std::string& text, const std::string& parameter) {
  const std::size_t at = text.find("\"" + parameter + "\" [");
  REQUIRE(at != std::string::npos);
  std::istringstream in(text.substr(text.find('[', at) + 1));
  std::vector<double> values;
  double v = 0.0;
  while (in >> v) values.push_back(v);
  return values;
}

/// Unpolarised Fresnel reflectance, written out here for the simulation.
double fresnel(double cos_i, double eta) {
  const double sin_t2 = (1.0 - cos_i * cos_i) / (eta * eta);
  if (sin_t2 >= 1.0) return 1.0;
  const double cos_t = std::sqrt(1.0 - sin_t2);
  const double rs = (cos_i - eta * cos_t) / (cos_i + eta * cos_t);
  const double rp = (eta * cos_i - cos_t) / (eta * cos_i + cos_t);
  return 0.5 * (rs * rs + rp * rp);
}

/// pbrt-v4's coateddiffuse with a smooth coat, lit at normal incidence, simulated as the random
/// walk its LayeredBxDF follows: through the coat (Fresnel), across the layer (exp(-t / cos)),
/// Lambertian reflection at the base, back up, out or reflected back in. The energy leaving
/// through the coat, without the coat's own specular reflection.
double simulated_coated_diffuse(double base, double eta, double thickness) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const int paths = 200000;
  double out = 0.0;
  for (int p = 0; p < paths; ++p) {
    double weight = (1.0 - fresnel(1.0, eta)) * std::exp(-thickness);
    for (int bounce = 0; bounce < 200 && weight > 1e-6; ++bounce) {
      weight *= base;
      const double mu = std::sqrt(u(rng));  // cosine-distributed direction up
      weight *= std::exp(-thickness / mu);
      const double reflect = fresnel(mu, 1.0 / eta);
      out += weight * (1.0 - reflect);
      weight *= reflect * std::exp(-thickness / mu);
    }
  }
  return out / paths;
}

}  // namespace

TEST_CASE("Mitsuba exports carry the version attribute on their root element", "[export][renderers]") {
  const GgxApproximation plastic = stand_in({0.4, 0.3, 0.2}, {0.04, 0.04, 0.04}, 0.2, 0.2, 0.0);
  const GgxApproximation principled = stand_in({0.4, 0.3, 0.2}, {0.04, 0.04, 0.04}, 0.3, 0.1, 0.0);
  const GgxApproximation metal = stand_in({0.0, 0.0, 0.0}, {0.95, 0.64, 0.54}, 0.2, 0.2, 0.0);
  for (const GgxApproximation& a : {plastic, principled, metal}) {
    const std::string xml = mitsuba_material(a, "fit.json");
    // The root element: the first element after the comments.
    std::size_t at = 0;
    while (xml.compare(at, 4, "<!--") == 0) at = xml.find("-->", at) + 4;
    at = xml.find('<', at);
    const std::string root = xml.substr(at, xml.find('>', at) - at);
    INFO(root);
    CHECK(root.rfind("<bsdf ", 0) == 0);
    CHECK_THAT(root, Contains("version=\"3.0.0\""));
  }
}

TEST_CASE("MaterialX specular_rotation is the angle over 360 deg, applied once", "[export][renderers]") {
  const GgxApproximation a = stand_in({0.3, 0.3, 0.3}, {0.04, 0.04, 0.04}, 0.3, 0.1, degrees_to_radians(30.0));
  const std::string mtlx = materialx_document(a, "fit.json");
  // standard_surface turns the anisotropy by specular_rotation x 360 deg: 30 deg is 1/12.
  CHECK_THAT(mtlx, Contains("name=\"specular_rotation\" type=\"float\" value=\"0.0833333\""));
  // The document carries the rotation: it must not also tell the user to rotate the frame.
  CHECK_THAT(mtlx, !Contains("rotate the mesh's tangent frame"));
  CHECK_THAT(mtlx, Contains("specular_rotation holds it"));
  // Mitsuba and pbrt have no such parameter: they still say so.
  CHECK_THAT(mitsuba_material(a, "fit.json"), Contains("rotate the mesh's tangent frame"));
}

TEST_CASE("pbrt's coateddiffuse renders the stand-in's diffuse albedo", "[export][renderers]") {
  // A smooth coat (pbrt treats alpha < 1e-3 as smooth), the simulation's case.
  const Rgb rho_d{0.5, 0.3, 0.1};
  const GgxApproximation a = stand_in(rho_d, {0.04, 0.04, 0.04}, 5e-4, 5e-4, 0.0);
  const std::string pbrt = pbrt_material(a, "fit.json");
  const std::vector<double> base = pbrt_values(pbrt, "rgb reflectance");
  const double eta = pbrt_values(pbrt, "float eta").at(0);
  const double thickness = pbrt_values(pbrt, "float thickness").at(0);
  REQUIRE(base.size() == 3);
  CHECK(pbrt_values(pbrt, "integer maxdepth").at(0) >= 32);
  for (int c = 0; c < 3; ++c) {
    const double rendered = simulated_coated_diffuse(base[c], eta, thickness);
    INFO("channel " << c << ": base " << base[c] << ", rendered " << rendered);
    CHECK(rendered == Approx(rho_d[c]).epsilon(0.05));
    // The closed form the export inverts agrees with the simulation.
    CHECK(coated_diffuse_albedo(base[c], eta, thickness) == Approx(rendered).epsilon(0.01));
  }
  // Writing rho_d itself as the base would render far darker (0.5 -> about 0.29).
  CHECK(simulated_coated_diffuse(0.5, eta, thickness) < 0.32);
}

TEST_CASE("a glossy coloured diffuse keeps its colour instead of becoming a metal", "[export][renderers]") {
  // A lacquered green table: strong specular, green diffuse of about its size.
  const GgxApproximation table = stand_in({0.007, 0.207, 0.007}, {0.21, 0.21, 0.21}, 0.1, 0.1, 0.0);
  CHECK(renderer_material(table.ggx) == RendererMaterial::coated_diffuse);
  CHECK_THAT(mitsuba_material(table, "fit.json"),
             Contains("diffuse_reflectance\" value=\"0.007, 0.207, 0.007\""));
  // A metal with a trace of diffuse is still a conductor.
  const GgxApproximation metal = stand_in({0.02, 0.02, 0.02}, {0.95, 0.64, 0.54}, 0.1, 0.1, 0.0);
  CHECK(renderer_material(metal.ggx) == RendererMaterial::conductor);
}

TEST_CASE("an isotropic fit's stand-in is called isotropic", "[export][renderers]") {
  const FittedBrdf brdf(
      test::model_with(test::elliptical_lobe(0.15, 0.15, 0.0), {0.4, 0.3, 0.2}, {0.04, 0.04, 0.04}));
  const ExportOutput out = export_fit(brdf, ExportTarget::mitsuba, "fit.json");
  REQUIRE_FALSE(out.notes.empty());
  CHECK_THAT(out.notes.front(), Contains("isotropic GGX + Lambert stand-in"));
  CHECK_THAT(out.notes.front(), !Contains("anisotropic"));
  CHECK_THAT(out.bytes, Contains(": isotropic GGX + Lambert fitted"));
}
