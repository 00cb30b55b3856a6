// The renderers' own formulas for the stand-in files (core/export/renderer_bsdf.h): each
// file's stated relRMS is recomputed from the file's own numbers through the formula; the
// formula differs from the idealised GGX + Lambert where the renderer does; the microfacet
// pieces meet their limits (a smooth interface, a white furnace, pbrt's coat at normal
// incidence).
#include <catch2/catch.hpp>

#include <cmath>
#include <random>
#include <regex>
#include <sstream>
#include <string>

#include "export/fit_export.h"
#include "export/renderer_bsdf.h"
#include "export/renderer_material.h"
#include "export/renderer_microfacet.h"
#include "export_test_support.h"

using namespace brdfmap;

namespace {

/// The three channels after `key` in the file: `name="key" value="a, b, c"` or `"rgb key" [ a b c ]`.
Rgb written_colour(const std::string& text, const std::string& key) {
  std::smatch match;
  const std::regex xml("name=\"" + key + "\"[^>]*value=\"([^\"]+)\"");
  const std::regex pbrt("\"rgb " + key + "\" \\[([^\\]]+)\\]");
  REQUIRE((std::regex_search(text, match, xml) || std::regex_search(text, match, pbrt)));
  std::string values = match[1];
  for (char& ch : values) ch = ch == ',' ? ' ' : ch;
  std::istringstream in(values);
  Rgb rgb{};
  in >> rgb[0] >> rgb[1] >> rgb[2];
  return rgb;
}

/// The relRMS of the renderer's own formula that the file states.
double stated_error(const std::string& text) {
  std::smatch match;
  REQUIRE(std::regex_search(text, match, std::regex("own formula for this material against the reconstruction: ([0-9.eE+-]+)")));
  return std::stod(match[1]);
}

struct Case {
  const char* name;
  FitParameters model;
};

std::vector<Case> cases() {
  GgxParameters plastic;
  plastic.alpha_x = plastic.alpha_y = 0.2;
  plastic.rho_d = {0.5, 0.3, 0.1};
  plastic.r0 = {0.04, 0.04, 0.04};
  return {
      {"GGX plastic (the idealised stand-in is exact)", model_of_ggx(plastic)},
      {"bumpy isotropic lacquer",
       test::model_with(test::elliptical_lobe(0.15, 0.15, 0.0), {0.4, 0.3, 0.2}, {0.05, 0.05, 0.05})},
      {"anisotropic turned lacquer",
       test::model_with(test::ggx_profile_lobe(0.3, 0.12, 0.35), {0.2, 0.1, 0.05}, {0.06, 0.05, 0.04})},
      {"metal", test::model_with(test::ggx_profile_lobe(0.2, 0.2, 0.0), {0.0, 0.0, 0.0}, {0.9, 0.6, 0.3})},
  };
}

const char* colour_key(ExportTarget target) {
  return target == ExportTarget::mitsuba ? "diffuse_reflectance"
         : target == ExportTarget::pbrt  ? "reflectance"
                                         : "base_color";
}

RendererFamily family(ExportTarget target) {
  return target == ExportTarget::mitsuba ? RendererFamily::mitsuba
         : target == ExportTarget::pbrt  ? RendererFamily::pbrt
                                         : RendererFamily::materialx;
}

/// pbrt-v4's coateddiffuse with a smooth coat lit from cos theta = mu_i, simulated as the random
/// walk its LayeredBxDF follows (Fresnel at the coat, exp(-t / cos) across the layer, a
/// Lambertian base): the fraction of the light that leaves through the coat after reaching the
/// base.
double walked_coated_diffuse(double mu_i, double base, double eta, double thickness) {
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const int paths = 200000;
  int escaped = 0;
  for (int p = 0; p < paths; ++p) {
    if (u(rng) < dielectric_fresnel(mu_i, eta)) continue;  // the coat's own reflection
    double mu = std::sqrt(1.0 - (1.0 - mu_i * mu_i) / (eta * eta));
    for (int bounce = 0; bounce < 200; ++bounce) {
      if (u(rng) > std::exp(-thickness / mu) || u(rng) > base) break;  // down, then the base
      mu = std::sqrt(u(rng));                                           // Lambertian, upwards
      if (u(rng) > std::exp(-thickness / mu)) break;
      if (u(rng) >= dielectric_fresnel(mu, 1.0 / eta)) {
        ++escaped;
        break;
      }
    }
  }
  return static_cast<double>(escaped) / paths;
}

}  // namespace

TEST_CASE("each stand-in file states its renderer's formula's error, recomputed from the file", "[export][renderers]") {
  for (const Case& c : cases()) {
    const FittedBrdf brdf(c.model);
    const GgxApproximation a = fit_ggx_approximation(brdf);
    const bool conductor = renderer_material(a.ggx) == RendererMaterial::conductor;
    for (ExportTarget target : {ExportTarget::mitsuba, ExportTarget::pbrt, ExportTarget::materialx}) {
      INFO(c.name << ", " << to_string(target));
      const std::string text = export_fit(brdf, target, "fit.json").bytes;
      // The colour as written (pbrt's base for metals is unused; MaterialX's base_color then
      // holds r0 and the formula ignores the colour).
      const bool principled = target == ExportTarget::mitsuba && mitsuba_is_principled(a);
      const Rgb colour =
          conductor ? Rgb{0.0, 0.0, 0.0} : written_colour(text, principled ? "base_color" : colour_key(target));
      const double recomputed = approximation_error(brdf, renderer_bsdf(family(target), a, colour));
      const double stated = stated_error(text);
      std::printf("%-46s %-9s stand-in relRMS %.5f  renderer formula %.5f\n", c.name, to_string(target), a.rel_rms_cos,
                  stated);
      // The colours are written to 6 significant digits: the recomputation moves by less.
      CHECK(std::abs(stated - recomputed) <= 1e-6 + 1e-5 * stated);
    }
  }
}

TEST_CASE("the renderer's formula is not the idealised stand-in's", "[export][renderers]") {
  // A GGX + Schlick + Lambert fit is its own stand-in (error 0), but no renderer evaluates
  // Schlick's Fresnel and a plain Lambert under a coat: each file states a larger error.
  const FittedBrdf brdf(cases().front().model);
  const GgxApproximation a = fit_ggx_approximation(brdf);
  REQUIRE(a.rel_rms_cos < 1e-6);
  for (ExportTarget target : {ExportTarget::mitsuba, ExportTarget::pbrt, ExportTarget::materialx}) {
    INFO(to_string(target));
    const RendererStandIn rendition = renderer_stand_in(brdf, a, family(target));
    CHECK(rendition.rel_rms_cos > 0.005);
    CHECK(stated_error(export_fit(brdf, target, "fit.json").bytes) == Approx(rendition.rel_rms_cos).epsilon(1e-6));
    // The colour fitted through the formula does better than writing rho_d unchanged (for pbrt,
    // than the base inverted at normal incidence).
    Rgb unfitted = a.ggx.rho_d;
    if (target == ExportTarget::pbrt) {
      for (int ch = 0; ch < 3; ++ch) unfitted[ch] = coated_diffuse_base(a.ggx.rho_d[ch], coat_ior(a.ggx), kPbrtCoatThickness);
    }
    CHECK(rendition.rel_rms_cos <= approximation_error(brdf, renderer_bsdf(family(target), a, unfitted)) + 1e-12);
    if (target == ExportTarget::pbrt) {
      // The fitted base still renders the fit's diffuse albedo at normal incidence within 5 %.
      for (int ch = 0; ch < 3; ++ch) {
        CHECK(coated_diffuse_albedo(rendition.diffuse_parameter[ch], coat_ior(a.ggx), kPbrtCoatThickness) ==
              Approx(a.ggx.rho_d[ch]).epsilon(0.05));
      }
    }
  }
}

TEST_CASE("the rough interface tends to the smooth one, and conserves what it does not lose", "[export][renderers]") {
  const double eta = 1.5;
  for (double mu : {0.2, 0.5, 0.9}) {
    INFO("mu " << mu);
    // Nearly smooth: transmittance 1 - F, reflectance F.
    CHECK(rough_transmittance(mu, 1e-4, eta) == Approx(1.0 - dielectric_fresnel(mu, eta)).margin(1e-3));
    CHECK(rough_reflectance(mu, 1e-4, eta) == Approx(dielectric_fresnel(mu, eta)).margin(1e-3));
    // Rough: reflected + transmitted <= 1 (the separable masking loses energy, never gains).
    CHECK(rough_transmittance(mu, 0.5, eta) + rough_reflectance(mu, 0.5, eta) <= 1.0 + 1e-9);
    CHECK(rough_transmittance(mu, 0.5, eta) + rough_reflectance(mu, 0.5, eta) > 0.7);
  }
  // A conductor with k = 0 is a dielectric; with eta = 1 its normal reflectance is k^2 / (4 + k^2).
  CHECK(conductor_fresnel(0.6, 1.5, 0.0) == Approx(dielectric_fresnel(0.6, 1.5)).epsilon(1e-9));
  // A black channel of a metal (eta 1, k 0): no interface, and no NaN at grazing.
  CHECK(conductor_fresnel(0.3, 1.0, 0.0) == Approx(0.0).margin(1e-12));
  CHECK(std::isfinite(conductor_fresnel(0.0, 1.0, 0.0)));
  CHECK(conductor_fresnel(0.0, 1.0, 0.5) == Approx(1.0));
  const double k = conductor_k({0.7, 0.7, 0.7})[0];
  CHECK(conductor_fresnel(1.0, 1.0, k) == Approx(0.7).epsilon(1e-9));
}

TEST_CASE("the MaterialX layering passes the white furnace and pbrt's coat renders rho at normal incidence", "[export][renderers]") {
  GgxApproximation a;
  a.ggx.alpha_x = a.ggx.alpha_y = 0.3;
  a.ggx.r0 = {0.04, 0.04, 0.04};
  a.ggx.rho_d = {0.5, 0.5, 0.5};
  a.isotropic = true;
  const RendererBsdf materialx = materialx_bsdf(a, {1.0, 1.0, 1.0});
  a.ggx.alpha_x = a.ggx.alpha_y = 1e-3;  // pbrt's smooth coat, whose albedo the random walk checks
  const Rgb base{0.8, 0.5, 0.2};
  const RendererBsdf pbrt = pbrt_bsdf(a, base);
  // Albedo towards the viewer k2: int f(k1, k2) cos theta_1 dw_1 by the midpoint rule in (mu^2, phi).
  auto albedo = [](const RendererBsdf& f, const Vec3& k2, bool diffuse_only) {
    const int n = 400;
    double sum = 0.0;
    for (int i = 0; i < n; ++i) {
      const double mu = std::sqrt((i + 0.5) / n), s = std::sqrt(1.0 - mu * mu);
      for (int j = 0; j < n; ++j) {
        const double phi = kTwoPi * (j + 0.5) / n;
        const Vec3 k1{s * std::cos(phi), s * std::sin(phi), mu};
        const double value = diffuse_only ? f.diffuse_weight()[0] * f.diffuse_shape()(k1, k2) : (*f.evaluate(k1, k2))[0];
        sum += value * kPi / (static_cast<double>(n) * n);  // cos dw = pi d(mu^2) dphi / (2 pi)
      }
    }
    return sum;
  };
  for (double mu : {0.3, 0.7, 1.0}) {
    const Vec3 view{std::sqrt(1.0 - mu * mu), 0.0, mu};
    INFO("view mu " << mu);
    // The base's colour 1 fills what the specular layer does not reflect: 1 in all.
    CHECK(albedo(materialx, view, false) == Approx(1.0).margin(0.01));
  }
  // pbrt: the diffuse term's albedo at normal incidence is the layered albedo that
  // test_renderer_material.cpp's random walk of pbrt's coateddiffuse checks.
  const double eta = coat_ior(a.ggx);
  CHECK(albedo(pbrt, {0.0, 0.0, 1.0}, true) ==
        Approx(coated_diffuse_albedo(base[0], eta, kPbrtCoatThickness)).epsilon(0.01));
  // And at oblique incidence, against the random walk of the layer started there (the diffuse
  // term's reciprocity makes its albedo towards the viewer the walk's from the light).
  for (double mu : {0.25, 0.6, 1.0}) {
    INFO("incidence mu " << mu);
    const Vec3 k{std::sqrt(1.0 - mu * mu), 0.0, mu};
    const double closed = albedo(pbrt, k, true), walked = walked_coated_diffuse(mu, base[0], eta, kPbrtCoatThickness);
    std::printf("pbrt coateddiffuse diffuse albedo at mu %.2f: closed form %.4f, random walk %.4f\n", mu, closed, walked);
    CHECK(closed == Approx(walked).epsilon(0.02));
  }
}

TEST_CASE("Mitsuba's principled diffuse is Disney's: Lambert at normal incidence, darker at grazing for a smooth one",
          "[export][renderers]") {
  GgxApproximation a;
  a.ggx.alpha_x = 0.09;
  a.ggx.alpha_y = 0.01;  // roughness (ax ay)^(1/4) = 0.17
  a.ggx.r0 = {0.04, 0.04, 0.04};
  a.ggx.rho_d = {0.5, 0.5, 0.5};
  a.isotropic = false;
  REQUIRE(mitsuba_is_principled(a));
  const RendererBsdf principled = mitsuba_bsdf(a, {1.0, 1.0, 1.0});
  const Vec3 normal{0.0, 0.0, 1.0};
  CHECK(principled.diffuse_shape()(normal, normal) == Approx(1.0 / kPi).epsilon(1e-12));
  // Both at 80 deg, mirrored: F = (1 - cos 80)^5 = 0.385, h = n, R_r = 2 r cos^2 80.
  const Vec3 grazing{std::sin(80.0 * kPi / 180.0), 0.0, std::cos(80.0 * kPi / 180.0)};
  const Vec3 mirrored{-grazing.x, 0.0, grazing.z};
  const double f = std::pow(1.0 - grazing.z, 5.0), r = std::pow(0.09 * 0.01, 0.25), rr = 2.0 * r * grazing.z * grazing.z;
  CHECK(principled.diffuse_shape()(grazing, mirrored) ==
        Approx(((1.0 - 0.5 * f) * (1.0 - 0.5 * f) + rr * (2.0 * f + f * f * (rr - 1.0))) / kPi).epsilon(1e-9));
  CHECK(principled.diffuse_shape()(grazing, mirrored) < 0.75 / kPi);
}
