// The fitted model as BRDF Explorer GLSL: formulas where core has them, tables where core
// evaluates mixtures or quadratures.
#include "export/brdf_explorer_writer.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "fit/fit_options.h"
#include "math/errors.h"

namespace brdfmap {
namespace {

// Below this h.z core takes p as 0 (model/microfacet_density.cpp, kMinHalfVectorZ).
constexpr double kMinHalfVectorZ = 1e-3;
// Components further than this many spacings from x contribute nothing (math/constrained_gmm).
constexpr double kCutoffSigmas = 9.0;

/// A GLSL float literal: 9 significant digits (exact for a 32-bit float), always with a '.'
/// or an exponent so it is never read as an int.
std::string literal(double value) {
  if (!std::isfinite(value)) throw InvalidArgument("brdf-explorer export: a model value is not finite");
  char text[40];
  std::snprintf(text, sizeof text, "%.9g", value);
  std::string out = text;
  if (out.find_first_of(".e") == std::string::npos) out += ".0";
  return out;
}

/// The rise exponent as a comment shows it: "5", "1", else the float literal.
std::string exponent_text(double n) {
  if (n == kSchlickRiseExponent) return "5";
  if (n == kLinearRiseExponent) return "1";
  return literal(n);
}

std::string vec3_literal(const Rgb& c) {
  return "vec3(" + literal(c[0]) + ", " + literal(c[1]) + ", " + literal(c[2]) + ")";
}

/// `const float NAME[N] = float[N](...);`, eight numbers a line.
std::string float_array(const std::string& name, const std::vector<double>& values) {
  const std::string n = std::to_string(values.size());
  std::string out = "const float " + name + "[" + n + "] = float[" + n + "](";
  for (std::size_t i = 0; i < values.size(); ++i) {
    out += (i % 8 == 0 ? "\n  " : " ") + literal(values[i]);
    if (i + 1 < values.size()) out += ",";
  }
  return out + ");\n";
}

/// One mixture tabulated on [lo, hi]: GLSL constants, the table and a lookup function NAME(x).
std::string mixture_table(const std::string& name, const ConstrainedGmm& mixture, double natural_lo,
                          double natural_hi, int nodes) {
  double lo = 0.0, hi = 0.0;
  const bool periodic = mixture.period > 0.0;
  if (periodic) {
    hi = mixture.period;
  } else {
    // The components' span (as MixtureLookup), cut to where the coordinate can lie.
    lo = std::max(natural_lo, mixture.mean(1) - kCutoffSigmas * mixture.spacing);
    hi = std::min(natural_hi, mixture.mean(mixture.size()) + kCutoffSigmas * mixture.spacing);
  }
  std::vector<double> values(static_cast<std::size_t>(nodes), 0.0);
  if (!(hi > lo)) {
    // The mixture vanishes wherever the coordinate can lie: a zero table on a nominal span.
    lo = natural_lo;
    hi = natural_lo + 1.0;
  } else {
    const double step = (hi - lo) / (nodes - 1);
    for (int i = 0; i < nodes; ++i) values[static_cast<std::size_t>(i)] = mixture.density(lo + i * step);
  }
  const double step = (hi - lo) / (nodes - 1);
  std::string out;
  out += "const float " + name + "_lo = " + literal(lo) + ";\n";
  out += "const float " + name + "_step = " + literal(step) + ";\n";
  out += "const int " + name + "_count = " + std::to_string(nodes) + ";\n";
  if (periodic) out += "const float " + name + "_period = " + literal(mixture.period) + ";\n";
  out += float_array(name + "_table", values);
  out += "float " + name + "(float x) {\n";
  if (periodic) out += "  x = mod(x, " + name + "_period);\n";
  out += "  float t = (x - " + name + "_lo) / " + name + "_step;\n";
  out += "  if (!(t >= 0.0) || t > float(" + name + "_count - 1)) return 0.0;\n";
  out += "  int i = min(int(t), " + name + "_count - 2);\n";
  out += "  float w = t - float(i);\n";
  out += "  return " + name + "_table[i] * (1.0 - w) + " + name + "_table[i + 1] * w;\n";
  out += "}\n";
  return out;
}

/// The elliptical mixture profile u(zeta), zeta in [0, 1].
std::string profile_table(const std::string& name, const MicrofacetDensity& density, int nodes) {
  const ConstrainedGmm& u = density.u();
  return mixture_table(name, u, 0.0, 1.0, nodes);
}

/// The rotated slopes (x / a_x, y / a_y) or the rotated disk / slope coordinates of h.
std::string rotation(const DensityParameters& p, bool slopes, const std::string& ax,
                     const std::string& ay) {
  const std::string c = literal(std::cos(p.phi0)), s = literal(std::sin(p.phi0));
  const std::string div = slopes ? " / h.z" : "";
  return "  float x = (h.x * " + c + " + h.y * " + s + ")" + div + ax + ";\n" +
         "  float y = (h.y * " + c + " - h.x * " + s + ")" + div + ay + ";\n";
}

std::string density_function(int lobe, const MicrofacetDensity& density, int nodes) {
  const DensityParameters& p = density.parameters();
  const std::string tag = "brdfmap_lobe" + std::to_string(lobe);
  std::string tables, body;
  body += "  if (h.z < " + literal(kMinHalfVectorZ) + ") return 0.0;\n";
  switch (p.form) {
    case DensityForm::elliptical: {
      body += rotation(p, true, " / " + literal(p.alpha_x), " / " + literal(p.alpha_y));
      body += "  float s = x * x + y * y;\n";
      body += "  float cos2 = h.z * h.z;\n";
      const std::string scale = literal(p.rho_s / (kPi * p.alpha_x * p.alpha_y));
      if (p.profile == ProfileShape::student_t) {
        body += "  return " + scale + " * exp(-" + literal(p.profile_nu + 1.0) + " * log(1.0 + " +
                literal(p.profile_beta / p.profile_nu) + " * s)) / (cos2 * cos2);\n";
      } else {
        tables += profile_table(tag + "_u", density, nodes);
        body += "  float root = sqrt(1.0 + s);\n";
        body += "  float zeta = sqrt(max(1.0 - 1.0 / root, 0.0));\n";
        body += "  return " + scale + " * " + tag + "_u(zeta) / (root * root * root * cos2 * cos2);\n";
      }
      break;
    }
    case DensityForm::separable: {
      tables += mixture_table(tag + "_u", density.u(), 0.0, kHalfPi, nodes);
      tables += mixture_table(tag + "_v", density.v(), 0.0, kTwoPi, nodes);
      body += "  float theta = acos(clamp(h.z, -1.0, 1.0));\n";
      body += "  float phi = atan(h.y, h.x);\n";
      body += "  if (phi < 0.0) phi += " + literal(kTwoPi) + ";\n";
      body += "  return " + literal(p.rho_s) + " * " + tag + "_u(theta) * " + tag + "_v(phi);\n";
      break;
    }
    case DensityForm::projected_disk: {
      tables += mixture_table(tag + "_u", density.u(), -1.0, 1.0, nodes);
      tables += mixture_table(tag + "_v", density.v(), -1.0, 1.0, nodes);
      body += rotation(p, false, "", "");
      body += "  return " + literal(p.rho_s) + " * " + tag + "_u(x) * " + tag + "_v(y);\n";
      break;
    }
    case DensityForm::slope_space: {
      tables += mixture_table(tag + "_u", density.u(), -1e30, 1e30, nodes);
      tables += mixture_table(tag + "_v", density.v(), -1e30, 1e30, nodes);
      body += rotation(p, true, "", "");
      body += "  return " + literal(p.rho_s) + " * " + tag + "_u(x) * " + tag +
              "_v(y) / (h.z * h.z * h.z);\n";
      break;
    }
  }
  return tables + "float " + tag + "_p(vec3 h) {\n" + body + "}\n";
}

/// g(k) of one lobe: its node values and the bilinear interpolation of ShadowingTable::g.
/// The lobe's factor p <h.n> / (4 g(k1) g(k2)), 0 for a lobe without mass.
std::string lobe_factor_function(const std::string& tag, const ShadowingTable& table) {
  std::string out = "float " + tag + "(vec3 k1, vec3 k2, vec3 h) {\n";
  if (!(table.mean_cosine() > 0.0)) return out + "  return 0.0;\n}\n";
  out += "  float p = " + tag + "_p(h);\n";
  out += "  if (!(p > 0.0)) return 0.0;\n";
  out += "  float value = p * " + tag + "_mean_cosine / (4.0 * " + tag + "_g(k1) * " + tag + "_g(k2));\n";
  out += "  return value > 0.0 && value < 3.0e38 ? value : 0.0;\n";
  out += "}\n";
  return out;
}

/// g(k) of a closed-form lobe (model/shadowing_table.h): its T table and the formula.
std::string closed_form_shadowing(const std::string& tag, const ShadowingTable& table,
                                  const DensityParameters& density, bool isotropic) {
  const int last = static_cast<int>(table.tail().size()) - 1;
  std::string out;
  out += "const float " + tag + "_mean_cosine = " + literal(table.mean_cosine()) + ";\n";
  out += "const float " + tag + "_g_floor = " + literal(table.floor()) + ";\n";
  out += "const float " + tag + "_g_tail_scale = " + literal(table.tail_scale()) + ";\n";
  out += "const float " + tag + "_g_root_beta = " + literal(table.root_beta()) + ";\n";
  out += "const float " + tag + "_g_alpha_x = " + literal(density.alpha_x) + ";\n";
  out += "const float " + tag + "_g_alpha_y = " + literal(density.alpha_y) + ";\n";
  out += "const float " + tag + "_g_cos_phi0 = " + literal(std::cos(density.phi0)) + ";\n";
  out += "const float " + tag + "_g_sin_phi0 = " + literal(std::sin(density.phi0)) + ";\n";
  out += float_array(tag + "_g_tail", table.tail());
  out += float_array(tag + "_g_tail_slope", table.tail_slope());
  out += "float " + tag + "_g(vec3 k) {\n";
  out += "  float len = length(k);\n";
  out += "  float kz = max(k.z, 0.0);\n";
  if (isotropic) {
    out += "  float along = " + tag + "_g_alpha_x * length(vec2(k.x, k.y));\n";
  } else {
    out += "  float kx = k.x * " + tag + "_g_cos_phi0 + k.y * " + tag + "_g_sin_phi0;\n";
    out += "  float ky = k.y * " + tag + "_g_cos_phi0 - k.x * " + tag + "_g_sin_phi0;\n";
    out += "  float along = length(vec2(" + tag + "_g_alpha_x * kx, " + tag + "_g_alpha_y * ky));\n";
  }
  out += "  float sz = " + tag + "_g_root_beta * kz;\n";
  out += "  if (!(along + sz > 0.0) || !(len > 0.0)) return " + tag + "_g_floor;\n";
  out += "  float u = sz / (along + sz) * " + literal(last) + ";\n";
  out += "  int i = clamp(int(u), 0, " + std::to_string(last - 1) + ");\n";
  out += "  float w = u - float(i);\n";
  out += "  float tau;\n";
  out += "  if (i == " + std::to_string(last - 1) + ") {\n";
  out += "    tau = " + tag + "_g_tail[i] * (1.0 - w);\n";
  out += "  } else {\n";
  out += "    float w2 = w * w, w3 = w2 * w;\n";
  out += "    tau = (2.0 * w3 - 3.0 * w2 + 1.0) * " + tag + "_g_tail[i] + (w3 - 2.0 * w2 + w) * " + tag +
         "_g_tail_slope[i] + (3.0 * w2 - 2.0 * w3) * " + tag + "_g_tail[i + 1] + (w3 - w2) * " + tag +
         "_g_tail_slope[i + 1];\n";
  out += "  }\n";
  out += "  return max((" + tag + "_mean_cosine * kz + along * " + tag + "_g_tail_scale * tau) / len, " + tag +
         "_g_floor);\n";
  out += "}\n";
  return out;
}

std::string shadowing_function(int lobe, const ShadowingTable& table, const DensityParameters& density,
                               bool isotropic, const ShadowingResolution& resolution) {
  const std::string tag = "brdfmap_lobe" + std::to_string(lobe);
  if (table.closed_form()) return closed_form_shadowing(tag, table, density, isotropic) + lobe_factor_function(tag, table);
  const int nt = resolution.table_theta, np = resolution.table_phi;
  const double node_step = 1.0 / (nt - 1), phi_step = kTwoPi / np;
  std::vector<double> values;
  for (int i = 0; i < nt; ++i) {
    const double x = 1.0 - i * node_step;
    const double theta = kHalfPi * (1.0 - x * x);
    for (int j = 0; j < (isotropic ? 1 : np); ++j) values.push_back(table.g_at(theta, j * phi_step));
  }
  std::string out;
  out += "const float " + tag + "_mean_cosine = " + literal(table.mean_cosine()) + ";\n";
  out += "const float " + tag + "_g_floor = " + literal(table.floor()) + ";\n";
  out += "const int " + tag + "_g_theta_count = " + std::to_string(nt) + ";\n";
  out += "const int " + tag + "_g_phi_count = " + std::to_string(isotropic ? 1 : np) + ";\n";
  out += float_array(tag + "_g_table", values);
  out += "float " + tag + "_g(vec3 k) {\n";
  out += "  ivec2 i; vec2 w;\n";
  out += "  brdfmap_g_theta_cell(k, " + tag + "_g_theta_count, i, w.x);\n";
  if (isotropic) {
    out += "  return max(" + tag + "_g_table[i.x] * (1.0 - w.x) + " + tag +
           "_g_table[i.y] * w.x, " + tag + "_g_floor);\n";
  } else {
    out += "  ivec2 j;\n";
    out += "  brdfmap_g_phi_cell(k, " + tag + "_g_phi_count, j, w.y);\n";
    out += "  int r0 = i.x * " + tag + "_g_phi_count, r1 = i.y * " + tag + "_g_phi_count;\n";
    out += "  float a = " + tag + "_g_table[r0 + j.x] * (1.0 - w.y) + " + tag + "_g_table[r0 + j.y] * w.y;\n";
    out += "  float b = " + tag + "_g_table[r1 + j.x] * (1.0 - w.y) + " + tag + "_g_table[r1 + j.y] * w.y;\n";
    out += "  return max(a * (1.0 - w.x) + b * w.x, " + tag + "_g_floor);\n";
  }
  out += "}\n";
  return out + lobe_factor_function(tag, table);
}

// The cell search of ShadowingTable::interpolate, shared by the lobes.
const char* kShadowingCells = R"(// theta nodes at pi/2 (1 - (1 - i / (n - 1))^2); phi nodes every 2 pi / n.
float brdfmap_node_theta(int i, int n) {
  float x = 1.0 - float(i) / float(n - 1);
  return 1.57079633 * (1.0 - x * x);
}
void brdfmap_g_theta_cell(vec3 k, int n, out ivec2 i, out float w) {
  float t = clamp(atan(length(vec2(k.x, k.y)), k.z), 0.0, 1.57079633);
  float ti = (1.0 - sqrt(max(1.0 - t / 1.57079633, 0.0))) * float(n - 1);
  i.x = clamp(int(ti), 0, n - 2);
  i.y = i.x + 1;
  float t0 = brdfmap_node_theta(i.x, n), t1 = brdfmap_node_theta(i.y, n);
  w = clamp((t - t0) / (t1 - t0), 0.0, 1.0);
}
void brdfmap_g_phi_cell(vec3 k, int n, out ivec2 j, out float w) {
  float phi = atan(k.y, k.x);
  if (phi < 0.0) phi += 6.28318531;
  float pj = phi / (6.28318531 / float(n));
  int whole = int(pj);
  w = pj - float(whole);
  j.x = whole >= n ? whole - n : whole;
  j.y = j.x + 1 == n ? 0 : j.x + 1;
}
)";

}  // namespace

std::string brdf_explorer_document(const FittedBrdf& brdf, const std::string& source,
                                   const BrdfExplorerOptions& options) {
  if (options.mixture_nodes < 2) throw InvalidArgument("brdf-explorer export: mixture_nodes must be >= 2");
  const FitParameters& parameters = brdf.parameters();
  const int lobes = brdf.lobe_count();
  std::string doc = "analytic\n\n";
  doc += "# The fitted semi-parametric Ashikhmin-Shirley BRDF of " + source + ", written by brdfmap:\n";
  doc += "#   f = rho_d / pi B + p(h) <h.n> F(k1.h) / (4 g(k1) g(k2)),  F = r0 + rise (1 - k1.h)^" + exponent_text(parameters.fresnel_exponent) + "\n";
  doc += parameters.body.kind == BodyKind::coated
             ? "#   B = (1 - s (1 - cos theta_i)^5) (1 - s (1 - cos theta_o)^5), s = " + literal(parameters.body.grazing) +
                   " (a coated body)\n"
         : parameters.body.kind == BodyKind::shadowed
             ? "#   B = 1 - s (1 - cos theta_i) (1 - cos theta_o), s = " + literal(parameters.body.grazing) +
                   " (a shadowed body)\n"
             : std::string("#   B = 1 (a Lambertian body)\n");
  doc += "# evaluated as brdfmap evaluates it (p and g from the tables below where brdfmap uses\n";
  doc += "# tables). " + std::to_string(lobes) + (lobes == 1 ? " lobe shared by the channels"
                                                              : " lobes, one per channel (r, g, b)") + ":";
  for (int lobe = 0; lobe < lobes; ++lobe) {
    const DensityParameters& p = brdf.density(lobe).parameters();
    doc += std::string(lobe ? "," : "") + " " + to_string(p.form);
    if (p.form == DensityForm::elliptical) {
      doc += std::string(" (") + (p.profile == ProfileShape::student_t ? "student-t" : "mixture") + " profile)";
    }
  }
  doc += ".\n";
  doc += "# X is the surface tangent (phi = 0), Y the bitangent, N the normal.\n\n";
  doc += "::begin parameters\n";
  doc += "bool show_diffuse 1\n";
  doc += "bool show_specular 1\n";
  doc += "::end parameters\n\n";
  doc += "::begin shader\n";
  doc += "const float brdfmap_pi = 3.14159265;\n";
  doc += "const vec3 brdfmap_rho_d = " + vec3_literal(parameters.rho_d) + ";\n";
  doc += "const vec3 brdfmap_fresnel_r0 = " + vec3_literal(parameters.fresnel_r0) + ";\n";
  doc += "const vec3 brdfmap_fresnel_rise = " + vec3_literal(parameters.fresnel_rise) + ";\n";
  doc += kShadowingCells;
  for (int lobe = 0; lobe < lobes; ++lobe) {
    doc += "\n// Lobe " + std::to_string(lobe) + "\n";
    doc += density_function(lobe, brdf.density(lobe), options.mixture_nodes);
    doc += shadowing_function(lobe, brdf.shadowing(lobe), brdf.density(lobe).parameters(),
                              brdf.density(lobe).isotropic(), options.shadowing);
  }
  doc += R"(
vec3 BRDF(vec3 L, vec3 V, vec3 N, vec3 X, vec3 Y) {
  vec3 k1 = vec3(dot(L, X), dot(L, Y), dot(L, N));
  vec3 k2 = vec3(dot(V, X), dot(V, Y), dot(V, N));
  if (k1.z <= 0.0 || k2.z <= 0.0) return vec3(0.0);
)";
  if (parameters.body.kind == BodyKind::coated) {
    // The coated body (model/body_reflection.h): a coat's transmission at both ends.
    doc += "  float brdfmap_mi = 1.0 - k1.z, brdfmap_mo = 1.0 - k2.z;\n";
    doc += "  float brdfmap_s = " + literal(parameters.body.grazing) + ";\n";
    doc += "  float brdfmap_body = (1.0 - brdfmap_s * pow(brdfmap_mi, 5.0)) * (1.0 - brdfmap_s * pow(brdfmap_mo, 5.0));\n";
    doc += "  vec3 value = show_diffuse ? brdfmap_rho_d / brdfmap_pi * brdfmap_body : vec3(0.0);\n";
  } else if (parameters.body.kind == BodyKind::shadowed) {
    // The shadowed body (model/body_reflection.h): falls where both directions are grazing.
    doc += "  float brdfmap_s = " + literal(parameters.body.grazing) + ";\n";
    doc += "  float brdfmap_body = 1.0 - brdfmap_s * (1.0 - k1.z) * (1.0 - k2.z);\n";
    doc += "  vec3 value = show_diffuse ? brdfmap_rho_d / brdfmap_pi * brdfmap_body : vec3(0.0);\n";
  } else {
    doc += "  vec3 value = show_diffuse ? brdfmap_rho_d / brdfmap_pi : vec3(0.0);\n";
  }
  doc += R"(  vec3 sum = k1 + k2;
  float len = length(sum);
  if (show_specular && len > 0.0) {
    vec3 h = sum / len;
    float m = 1.0 - clamp(dot(normalize(k1), h), 0.0, 1.0);
)";
  // The rise (1 - c)^n (model/model_parameters.h, rise_term): Schlick's fifth power multiplied
  // out, the linear one as it is, any other n through pow.
  if (parameters.fresnel_exponent == kSchlickRiseExponent) {
    doc += "    float m2 = m * m;\n    float rise = m2 * m2 * m;\n";
  } else if (parameters.fresnel_exponent == kLinearRiseExponent) {
    doc += "    float rise = m;\n";
  } else {
    doc += "    float rise = pow(m, " + literal(parameters.fresnel_exponent) + ");\n";
  }
  doc += "    vec3 amplitude = brdfmap_fresnel_r0 + brdfmap_fresnel_rise * rise;\n";
  if (lobes == 1) {
    doc += "    value += brdfmap_lobe0(k1, k2, h) * amplitude;\n";
  } else {
    doc += "    value += vec3(brdfmap_lobe0(k1, k2, h), brdfmap_lobe1(k1, k2, h), "
           "brdfmap_lobe2(k1, k2, h)) * amplitude;\n";
  }
  doc += "  }\n  return max(value, vec3(0.0));\n}\n";
  doc += "::end shader\n";
  return doc;
}

std::string brdf_explorer_shader(const std::string& document) {
  const std::string begin = "::begin shader\n", end = "::end shader";
  const auto first = document.find(begin);
  if (first == std::string::npos) return "";
  const auto start = first + begin.size();
  const auto last = document.find(end, start);
  if (last == std::string::npos) return "";
  return document.substr(start, last - start);
}

}  // namespace brdfmap
