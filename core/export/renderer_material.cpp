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

std::string triple(const Rgb& rgb, const char* separator) {
  return number(rgb[0]) + separator + number(rgb[1]) + separator + number(rgb[2]);
}

/// k of a conductor with eta = 1 whose normal-incidence reflectance is r0:
/// r0 = k^2 / (4 + k^2).
Rgb conductor_k(const Rgb& r0) {
  Rgb k{};
  for (int c = 0; c < 3; ++c) {
    const double r = std::clamp(r0[c], 0.0, 0.999);
    k[c] = 2.0 * std::sqrt(r / (1.0 - r));
  }
  return k;
}

/// The comment lines every export starts with, without comment markers.
std::vector<std::string> header_lines(const GgxApproximation& a, const std::string& source) {
  std::vector<std::string> lines;
  lines.push_back("brdfmap export of " + source +
                  ": anisotropic GGX + Lambert fitted to the reconstruction");
  lines.push_back("relRMS (cos-weighted, whole hemisphere) against the reconstruction: " +
                  number(a.rel_rms_cos));
  lines.push_back("alpha_x " + number(a.ggx.alpha_x) + ", alpha_y " + number(a.ggx.alpha_y) +
                  ", r0 " + triple(a.ggx.r0, " ") + ", rho_d " + triple(a.ggx.rho_d, " "));
  if (needs_tangent_rotation(a)) {
    lines.push_back("alpha_x lies along the tangent turned by " +
                    number(radians_to_degrees(a.ggx.tangent_angle)) +
                    " deg about the normal (from +u towards +v): rotate the mesh's tangent "
                    "frame by that angle");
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

RendererMaterial renderer_material(const GgxParameters& ggx) {
  const double largest_diffuse = std::max({ggx.rho_d[0], ggx.rho_d[1], ggx.rho_d[2]});
  const double largest_r0 = std::max({ggx.r0[0], ggx.r0[1], ggx.r0[2]});
  // Dielectrics reflect 2-8 % at normal incidence; well above that only a metal does.
  return largest_diffuse < 0.01 || largest_r0 >= 0.2 ? RendererMaterial::conductor
                                                     : RendererMaterial::coated_diffuse;
}

double coat_ior(const GgxParameters& ggx) {
  const double r0 = std::clamp((ggx.r0[0] + ggx.r0[1] + ggx.r0[2]) / 3.0, 1e-4, 0.5);
  const double root = std::sqrt(r0);
  return (1.0 + root) / (1.0 - root);
}

std::string mitsuba_material(const GgxApproximation& a, const std::string& source) {
  std::string text = commented(header_lines(a, source), "<!-- ", " -->");
  const GgxParameters& g = a.ggx;
  if (renderer_material(g) == RendererMaterial::conductor) {
    text += "<bsdf type=\"roughconductor\" id=\"brdfmap\">\n"
            "    <string name=\"distribution\" value=\"ggx\"/>\n"
            "    <float name=\"alpha_u\" value=\"" + number(g.alpha_x) + "\"/>\n"
            "    <float name=\"alpha_v\" value=\"" + number(g.alpha_y) + "\"/>\n"
            "    <rgb name=\"eta\" value=\"1, 1, 1\"/>\n"
            "    <rgb name=\"k\" value=\"" + triple(conductor_k(g.r0), ", ") + "\"/>\n"
            "</bsdf>\n";
  } else if (a.isotropic) {
    text += "<bsdf type=\"roughplastic\" id=\"brdfmap\">\n"
            "    <string name=\"distribution\" value=\"ggx\"/>\n"
            "    <float name=\"alpha\" value=\"" + number(g.alpha_x) + "\"/>\n"
            "    <float name=\"int_ior\" value=\"" + number(coat_ior(g)) + "\"/>\n"
            "    <float name=\"ext_ior\" value=\"1\"/>\n"
            "    <rgb name=\"diffuse_reflectance\" value=\"" + triple(g.rho_d, ", ") + "\"/>\n"
            "</bsdf>\n";
  } else {
    // principled: alpha_u = r^2 / aspect, alpha_v = r^2 aspect, aspect = sqrt(1 - 0.9 an).
    const double roughness = std::pow(g.alpha_x * g.alpha_y, 0.25);
    const double anisotropic = std::clamp((1.0 - g.alpha_y / g.alpha_x) / 0.9, 0.0, 1.0);
    text += "<bsdf type=\"principled\" id=\"brdfmap\">\n"
            "    <rgb name=\"base_color\" value=\"" + triple(g.rho_d, ", ") + "\"/>\n"
            "    <float name=\"roughness\" value=\"" + number(roughness) + "\"/>\n"
            "    <float name=\"anisotropic\" value=\"" + number(anisotropic) + "\"/>\n"
            "    <float name=\"eta\" value=\"" + number(coat_ior(g)) + "\"/>\n"
            "    <float name=\"metallic\" value=\"0\"/>\n"
            "</bsdf>\n";
  }
  return text;
}

std::string pbrt_material(const GgxApproximation& a, const std::string& source) {
  std::string text = commented(header_lines(a, source), "# ", "");
  const GgxParameters& g = a.ggx;
  const std::string roughness = "    \"float uroughness\" [ " + number(g.alpha_x) +
                                " ]\n    \"float vroughness\" [ " + number(g.alpha_y) +
                                " ]\n    \"bool remaproughness\" [ false ]\n";
  if (renderer_material(g) == RendererMaterial::conductor) {
    text += "MakeNamedMaterial \"brdfmap\"\n    \"string type\" [ \"conductor\" ]\n"
            "    \"rgb reflectance\" [ " + triple(g.r0, " ") + " ]\n" + roughness;
  } else {
    text += "MakeNamedMaterial \"brdfmap\"\n    \"string type\" [ \"coateddiffuse\" ]\n"
            "    \"rgb reflectance\" [ " + triple(g.rho_d, " ") + " ]\n"
            "    \"float eta\" [ " + number(coat_ior(g)) + " ]\n" + roughness;
  }
  return text;
}

std::string materialx_document(const GgxApproximation& a, const std::string& source) {
  const GgxParameters& g = a.ggx;
  std::string text = "<?xml version=\"1.0\"?>\n" + commented(header_lines(a, source), "<!-- ", " -->");
  // standard_surface: alpha_x = r^2 / aspect, alpha_y = r^2 aspect, aspect = sqrt(1 - anisotropy).
  const double roughness = std::pow(g.alpha_x * g.alpha_y, 0.25);
  const double anisotropy = std::clamp(1.0 - g.alpha_y / g.alpha_x, 0.0, 0.98);
  const bool metal = renderer_material(g) == RendererMaterial::conductor;
  auto input = [](const std::string& name, const std::string& type, const std::string& value) {
    return "    <input name=\"" + name + "\" type=\"" + type + "\" value=\"" + value + "\" />\n";
  };
  text += "<materialx version=\"1.38\">\n  <standard_surface name=\"brdfmap_surface\" type=\"surfaceshader\">\n";
  text += input("base", "float", "1");
  text += input("base_color", "color3", triple(metal ? g.r0 : g.rho_d, ", "));
  text += input("metalness", "float", metal ? "1" : "0");
  text += input("specular", "float", "1");
  text += input("specular_color", "color3", "1, 1, 1");
  text += input("specular_roughness", "float", number(roughness));
  text += input("specular_anisotropy", "float", number(anisotropy));
  // specular_rotation: 1 is a half turn (the axis repeats after 180 deg).
  text += input("specular_rotation", "float", number(wrap_angle(g.tangent_angle, kPi) / kPi));
  if (!metal) text += input("specular_IOR", "float", number(coat_ior(g)));
  text += "  </standard_surface>\n"
          "  <surfacematerial name=\"brdfmap\" type=\"material\">\n"
          "    <input name=\"surfaceshader\" type=\"surfaceshader\" nodename=\"brdfmap_surface\" />\n"
          "  </surfacematerial>\n</materialx>\n";
  return text;
}

}  // namespace brdfmap
