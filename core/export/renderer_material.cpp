#include "export/renderer_material.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

namespace brdfmap {
namespace {

std::string number(double value) {
  char text[32];
  std::snprintf(text, sizeof text, "%.6g", value);
  return text;
}

std::string precise(double value) {
  char text[32];
  std::snprintf(text, sizeof text, "%.9g", value);
  return text;
}

std::string triple(const Rgb& rgb, const char* separator) {
  return number(rgb[0]) + separator + number(rgb[1]) + separator + number(rgb[2]);
}

/// The comment lines every export starts with, without comment markers. `rotation_written`:
/// the material carries the tangent rotation itself (MaterialX), so the user must not apply it.
std::vector<std::string> header_lines(const GgxApproximation& a, const std::string& source,
                                      const RendererStandIn* rendition, const std::string& renderer,
                                      bool rotation_written = false) {
  std::vector<std::string> lines;
  lines.push_back("brdfmap export of " + source + ": " +
                  (a.isotropic ? "isotropic" : "anisotropic") +
                  " GGX + Lambert fitted to the reconstruction");
  if (rendition != nullptr) {
    lines.push_back("relRMS (cos-weighted, whole hemisphere) of " + renderer +
                    "'s own formula for this material against the reconstruction: " +
                    precise(rendition->rel_rms_cos) + " (the GGX + Lambert stand-in's: " +
                    number(a.rel_rms_cos) + ")");
  } else {
    lines.push_back("relRMS (cos-weighted, whole hemisphere) of the idealised GGX + Lambert stand-in "
                    "against the reconstruction: " + number(a.rel_rms_cos));
  }
  lines.push_back("alpha_x " + number(a.ggx.alpha_x) + ", alpha_y " + number(a.ggx.alpha_y) +
                  ", r0 " + triple(a.ggx.r0, " ") + ", rho_d " + triple(a.ggx.rho_d, " "));
  if (needs_tangent_rotation(a)) {
    const std::string turned = "alpha_x lies along the tangent turned by " +
                               number(radians_to_degrees(a.ggx.tangent_angle)) +
                               " deg about the normal (from +u towards +v)";
    lines.push_back(rotation_written ? turned + ": specular_rotation holds it (do not also "
                                                "rotate the tangent frame)"
                                     : turned + ": rotate the mesh's tangent frame by that angle");
  }
  const double largest_diffuse = std::max({a.ggx.rho_d[0], a.ggx.rho_d[1], a.ggx.rho_d[2]});
  if (renderer_material(a.ggx) == RendererMaterial::conductor && largest_diffuse > 0.0) {
    lines.push_back("written as a conductor: the stand-in's diffuse term (rho_d up to " +
                    number(largest_diffuse) + ") is left out");
  }
  return lines;
}

std::string commented(const std::vector<std::string>& lines, const std::string& prefix,
                      const std::string& suffix) {
  std::string text;
  for (const auto& line : lines) text += prefix + line + suffix + "\n";
  return text;
}

}  // namespace

Rgb conductor_k(const Rgb& r0) {
  Rgb k{};
  for (int c = 0; c < 3; ++c) {
    const double r = std::clamp(r0[c], 0.0, 0.999);
    k[c] = 2.0 * std::sqrt(r / (1.0 - r));
  }
  return k;
}

RendererMaterial renderer_material(const GgxParameters& ggx) {
  const double largest_diffuse = std::max({ggx.rho_d[0], ggx.rho_d[1], ggx.rho_d[2]});
  const double largest_r0 = std::max({ggx.r0[0], ggx.r0[1], ggx.r0[2]});
  // Dielectrics reflect 2-8 % at normal incidence; well above that only a metal does. But a
  // strong specular over a diffuse colour of its own size (a lacquered green table) is a
  // coated diffuse: a conductor would drop the colour. Only a diffuse term small next to the
  // specular one is left out.
  const bool metal_like = largest_r0 >= 0.2 && largest_diffuse < kMetalDiffuseShare * largest_r0;
  return largest_diffuse < 0.01 || metal_like ? RendererMaterial::conductor
                                              : RendererMaterial::coated_diffuse;
}

double dielectric_fresnel(double cos_i, double eta) {
  cos_i = std::clamp(cos_i, 0.0, 1.0);
  const double sin_t2 = (1.0 - cos_i * cos_i) / (eta * eta);
  // Total internal reflection (eta < 1: from the denser side).
  if (sin_t2 >= 1.0) return 1.0;
  const double cos_t = std::sqrt(1.0 - sin_t2);
  const double parallel = (eta * cos_i - cos_t) / (eta * cos_i + cos_t);
  const double perpendicular = (cos_i - eta * cos_t) / (cos_i + eta * cos_t);
  return 0.5 * (parallel * parallel + perpendicular * perpendicular);
}

namespace {

/// The coat's terms of coated_diffuse_albedo: k = (1 - F(1)) exp(-t) E, and R.
struct CoatTerms {
  double k = 0.0;
  double returning = 0.0;
};

CoatTerms coat_terms(double eta, double thickness) {
  // Cosine-weighted averages over the directions leaving the base (mu = cos theta inside),
  // by the midpoint rule in mu^2, in which the measure 2 mu dmu is uniform.
  const int steps = 4000;
  double escaping = 0.0, returning = 0.0;
  for (int k = 0; k < steps; ++k) {
    const double mu = std::sqrt((k + 0.5) / steps);
    const double inside = dielectric_fresnel(mu, 1.0 / eta);
    const double e = std::exp(-thickness / mu);
    escaping += (1.0 - inside) * e / steps;
    returning += inside * e * e / steps;
  }
  const double entering = (1.0 - dielectric_fresnel(1.0, eta)) * std::exp(-thickness);
  return {entering * escaping, returning};
}

}  // namespace

double coated_diffuse_albedo(double rho, double eta, double thickness) {
  const CoatTerms coat = coat_terms(eta, thickness);
  return coat.k * rho / (1.0 - rho * coat.returning);
}

double coat_internal_reflectance(double eta, double thickness) { return coat_terms(eta, thickness).returning; }

double coated_diffuse_base(double albedo, double eta, double thickness) {
  // A (1 - rho R) = k rho, solved for rho.
  const CoatTerms coat = coat_terms(eta, thickness);
  const double target = std::max(0.0, albedo);
  return std::clamp(target / (coat.k + target * coat.returning), 0.0, 1.0);
}

double coat_ior(const GgxParameters& ggx) {
  const double r0 = std::clamp((ggx.r0[0] + ggx.r0[1] + ggx.r0[2]) / 3.0, 1e-4, 0.5);
  const double root = std::sqrt(r0);
  return (1.0 + root) / (1.0 - root);
}

std::string mitsuba_material(const GgxApproximation& a, const std::string& source,
                             const RendererStandIn* rendition) {
  std::string text = commented(header_lines(a, source, rendition, "Mitsuba 3"), "<!-- ", " -->");
  const GgxParameters& g = a.ggx;
  const Rgb colour = rendition != nullptr ? rendition->diffuse_parameter : g.rho_d;
  if (renderer_material(g) == RendererMaterial::conductor) {
    text += "<bsdf type=\"roughconductor\" id=\"brdfmap\" version=\"3.0.0\">\n"
            "    <string name=\"distribution\" value=\"ggx\"/>\n"
            "    <float name=\"alpha_u\" value=\"" + number(g.alpha_x) + "\"/>\n"
            "    <float name=\"alpha_v\" value=\"" + number(g.alpha_y) + "\"/>\n"
            "    <rgb name=\"eta\" value=\"1, 1, 1\"/>\n"
            "    <rgb name=\"k\" value=\"" + triple(conductor_k(g.r0), ", ") + "\"/>\n"
            "</bsdf>\n";
  } else if (a.isotropic) {
    text += "<bsdf type=\"roughplastic\" id=\"brdfmap\" version=\"3.0.0\">\n"
            "    <string name=\"distribution\" value=\"ggx\"/>\n"
            "    <float name=\"alpha\" value=\"" + number(g.alpha_x) + "\"/>\n"
            "    <float name=\"int_ior\" value=\"" + number(coat_ior(g)) + "\"/>\n"
            "    <float name=\"ext_ior\" value=\"1\"/>\n"
            "    <rgb name=\"diffuse_reflectance\" value=\"" + triple(colour, ", ") + "\"/>\n"
            "</bsdf>\n";
  } else {
    // principled: alpha_u = r^2 / aspect, alpha_v = r^2 aspect, aspect = sqrt(1 - 0.9 an).
    const double roughness = std::pow(g.alpha_x * g.alpha_y, 0.25);
    const double anisotropic = std::clamp((1.0 - g.alpha_y / g.alpha_x) / 0.9, 0.0, 1.0);
    text += "<bsdf type=\"principled\" id=\"brdfmap\" version=\"3.0.0\">\n"
            "    <rgb name=\"base_color\" value=\"" + triple(colour, ", ") + "\"/>\n"
            "    <float name=\"roughness\" value=\"" + number(roughness) + "\"/>\n"
            "    <float name=\"anisotropic\" value=\"" + number(anisotropic) + "\"/>\n"
            "    <float name=\"eta\" value=\"" + number(coat_ior(g)) + "\"/>\n"
            "    <float name=\"metallic\" value=\"0\"/>\n"
            "</bsdf>\n";
  }
  return text;
}

std::string pbrt_material(const GgxApproximation& a, const std::string& source,
                          const RendererStandIn* rendition) {
  std::string text = commented(header_lines(a, source, rendition, "pbrt-v4"), "# ", "");
  const GgxParameters& g = a.ggx;
  const std::string roughness = "    \"float uroughness\" [ " + number(g.alpha_x) +
                                " ]\n    \"float vroughness\" [ " + number(g.alpha_y) +
                                " ]\n    \"bool remaproughness\" [ false ]\n";
  if (renderer_material(g) == RendererMaterial::conductor) {
    text += "MakeNamedMaterial \"brdfmap\"\n    \"string type\" [ \"conductor\" ]\n"
            "    \"rgb reflectance\" [ " + triple(g.r0, " ") + " ]\n" + roughness;
  } else {
    // coateddiffuse's reflectance is the base under the coat: fitted through pbrt's layering
    // (renderer_bsdf.h), or else the base whose layered albedo at normal incidence is the
    // stand-in's rho_d (renderer_material.h).
    const double eta = coat_ior(g);
    Rgb base{};
    for (int c = 0; c < 3; ++c) base[c] = coated_diffuse_base(g.rho_d[c], eta, kPbrtCoatThickness);
    if (rendition != nullptr) base = rendition->diffuse_parameter;
    text += "MakeNamedMaterial \"brdfmap\"\n    \"string type\" [ \"coateddiffuse\" ]\n"
            "    \"rgb reflectance\" [ " + triple(base, " ") + " ]\n"
            "    \"float eta\" [ " + number(eta) + " ]\n"
            "    \"float thickness\" [ " + number(kPbrtCoatThickness) + " ]\n"
            "    \"integer maxdepth\" [ " + std::to_string(kPbrtCoatMaxDepth) + " ]\n" + roughness;
  }
  return text;
}

std::string materialx_document(const GgxApproximation& a, const std::string& source,
                               const RendererStandIn* rendition) {
  const GgxParameters& g = a.ggx;
  std::string text = "<?xml version=\"1.0\"?>\n" +
                     commented(header_lines(a, source, rendition, "MaterialX standard_surface", true), "<!-- ", " -->");
  const Rgb colour = rendition != nullptr ? rendition->diffuse_parameter : g.rho_d;
  // standard_surface: alpha_x = r^2 / aspect, alpha_y = r^2 aspect, aspect = sqrt(1 - anisotropy).
  const double roughness = std::pow(g.alpha_x * g.alpha_y, 0.25);
  const double anisotropy = std::clamp(1.0 - g.alpha_y / g.alpha_x, 0.0, 0.98);
  const bool metal = renderer_material(g) == RendererMaterial::conductor;
  auto input = [](const std::string& name, const std::string& type, const std::string& value) {
    return "    <input name=\"" + name + "\" type=\"" + type + "\" value=\"" + value + "\" />\n";
  };
  text += "<materialx version=\"1.38\">\n  <standard_surface name=\"brdfmap_surface\" type=\"surfaceshader\">\n";
  text += input("base", "float", "1");
  text += input("base_color", "color3", triple(metal ? g.r0 : colour, ", "));
  text += input("metalness", "float", metal ? "1" : "0");
  text += input("specular", "float", "1");
  text += input("specular_color", "color3", "1, 1, 1");
  text += input("specular_roughness", "float", number(roughness));
  text += input("specular_anisotropy", "float", number(anisotropy));
  // specular_rotation: standard_surface turns the anisotropy axis by specular_rotation x 360
  // deg; the axis repeats after 180 deg, so [0, 0.5) covers every rotation.
  text += input("specular_rotation", "float", number(wrap_angle(g.tangent_angle, kPi) / kTwoPi));
  if (!metal) text += input("specular_IOR", "float", number(coat_ior(g)));
  text += "  </standard_surface>\n"
          "  <surfacematerial name=\"brdfmap\" type=\"material\">\n"
          "    <input name=\"surfaceshader\" type=\"surfaceshader\" nodename=\"brdfmap_surface\" />\n"
          "  </surfacematerial>\n</materialx>\n";
  return text;
}

}  // namespace brdfmap
