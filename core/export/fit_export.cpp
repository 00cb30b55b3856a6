#include "export/fit_export.h"

#include <cstdio>

#include "export/brdf_explorer_writer.h"
#include "export/ggx_approximation.h"
#include "export/merl_writer.h"
#include "export/renderer_bsdf.h"
#include "export/renderer_material.h"
#include "export/rgl_writer.h"
#include "math/errors.h"
#include "sampling/directional_albedo.h"

namespace brdfmap {
namespace {

std::string number(double value, const char* format = "%.6g") {
  char text[32];
  std::snprintf(text, sizeof text, format, value);
  return text;
}

bool fit_is_isotropic(const FittedBrdf& brdf) {
  for (int lobe = 0; lobe < brdf.lobe_count(); ++lobe) {
    if (!brdf.density(lobe).isotropic()) return false;
  }
  return true;
}

std::string albedo_csv(const std::vector<AlbedoRow>& rows, const std::vector<std::string>& notes) {
  std::string text;
  for (const auto& note : notes) text += "# " + note + "\n";
  text += "theta_i_deg,E_r,E_g,E_b,specular_r,specular_g,specular_b\n";
  for (const AlbedoRow& row : rows) {
    text += number(radians_to_degrees(row.theta_i), "%.4f");
    for (double v : row.total) text += "," + number(v, "%.8g");
    for (double v : row.specular) text += "," + number(v, "%.8g");
    text += "\n";
  }
  return text;
}

RendererFamily family_of(ExportTarget target) {
  if (target == ExportTarget::mitsuba) return RendererFamily::mitsuba;
  if (target == ExportTarget::pbrt) return RendererFamily::pbrt;
  return RendererFamily::materialx;
}

ExportOutput stand_in_output(const FittedBrdf& brdf, const GgxApproximation& approximation, ExportTarget target,
                             const std::string& source) {
  ExportOutput out;
  const RendererStandIn rendition = renderer_stand_in(brdf, approximation, family_of(target));
  const std::string kind = std::string(approximation.isotropic ? "isotropic" : "anisotropic") + " GGX + Lambert stand-in";
  out.notes.push_back(kind + " as " + to_string(target) + " renders it: relRMS " +
                      number(rendition.rel_rms_cos, "%.4f") +
                      " against the reconstruction (cos-weighted, whole hemisphere; the idealised stand-in's " +
                      number(approximation.rel_rms_cos, "%.4f") + ")");
  if (needs_tangent_rotation(approximation)) {
    // MaterialX's specular_rotation carries the rotation; the other two have no parameter.
    out.notes.push_back("alpha_x lies along the tangent turned by " +
                        number(radians_to_degrees(approximation.ggx.tangent_angle), "%.2f") +
                        (target == ExportTarget::materialx
                             ? " deg: specular_rotation holds it (do not also rotate the "
                               "tangent frame)"
                             : " deg: rotate the tangent frame by that angle"));
  }
  if (target == ExportTarget::mitsuba) {
    out.bytes = mitsuba_material(approximation, source, &rendition);
    out.media_type = "application/xml";
    out.extension = ".xml";
  } else if (target == ExportTarget::pbrt) {
    out.bytes = pbrt_material(approximation, source, &rendition);
    out.media_type = "text/plain";
    out.extension = ".pbrt";
  } else {
    out.bytes = materialx_document(approximation, source, &rendition);
    out.media_type = "application/xml";
    out.extension = ".mtlx";
  }
  return out;
}

}  // namespace

bool is_stand_in(ExportTarget target) {
  return target == ExportTarget::mitsuba || target == ExportTarget::pbrt || target == ExportTarget::materialx;
}

std::vector<std::pair<ExportTarget, ExportOutput>> stand_in_exports(const FittedBrdf& brdf,
                                                                    const std::string& source) {
  const GgxApproximation approximation = fit_ggx_approximation(brdf);
  std::vector<std::pair<ExportTarget, ExportOutput>> out;
  for (ExportTarget t : {ExportTarget::mitsuba, ExportTarget::pbrt, ExportTarget::materialx}) {
    out.emplace_back(t, stand_in_output(brdf, approximation, t, source));
  }
  return out;
}

ExportTarget parse_export_target(const std::string& name) {
  for (ExportTarget t : {ExportTarget::mitsuba, ExportTarget::pbrt, ExportTarget::materialx,
                         ExportTarget::merl, ExportTarget::albedo, ExportTarget::brdf_explorer,
                         ExportTarget::rgl, ExportTarget::rgl_spectral}) {
    if (name == to_string(t)) return t;
  }
  throw InvalidArgument("unknown export '" + name + "'; expected one of " + export_target_names());
}

const char* to_string(ExportTarget target) {
  switch (target) {
    case ExportTarget::mitsuba: return "mitsuba";
    case ExportTarget::pbrt: return "pbrt";
    case ExportTarget::materialx: return "materialx";
    case ExportTarget::merl: return "merl";
    case ExportTarget::albedo: return "albedo";
    case ExportTarget::brdf_explorer: return "brdf-explorer";
    case ExportTarget::rgl: return "rgl";
    case ExportTarget::rgl_spectral: return "rgl-spectral";
  }
  return "?";
}

const char* export_target_names() {
  return "mitsuba, pbrt, materialx, merl, albedo, brdf-explorer, rgl, rgl-spectral";
}

bool amplitude_bounded(const FitParameters& parameters) {
  for (int c = 0; c < 3; ++c) {
    if (parameters.fresnel_r0[c] > 1.0 || parameters.fresnel_r0[c] + parameters.fresnel_rise[c] > 1.0) {
      return false;
    }
  }
  return true;
}

ExportOutput export_fit(const FittedBrdf& brdf, ExportTarget target, const std::string& source) {
  ExportOutput out;
  switch (target) {
    case ExportTarget::mitsuba:
    case ExportTarget::pbrt:
    case ExportTarget::materialx:
      return stand_in_output(brdf, fit_ggx_approximation(brdf), target, source);
    case ExportTarget::merl: {
      MerlWriteOptions options;
      options.average_azimuths = !fit_is_isotropic(brdf);
      out.bytes = merl_bytes(brdf, options);
      out.media_type = "application/octet-stream";
      out.extension = ".binary";
      out.notes.push_back(options.average_azimuths
                              ? "anisotropic fit: the MERL file holds its azimuthal average over " +
                                    std::to_string(options.azimuths) +
                                    " phi_h (MERL tables are isotropic)"
                              : "isotropic fit: the MERL file holds the reconstruction exactly");
      break;
    }
    case ExportTarget::albedo: {
      const auto rows = directional_albedo(brdf);
      const double largest = largest_specular_albedo(rows);
      const bool bounded = amplitude_bounded(brdf.parameters());
      out.notes.push_back("directional albedo E(theta_i) of " + source +
                          (fit_is_isotropic(brdf) ? "" : ", averaged over phi_i"));
      std::string furnace = "white furnace: largest specular albedo " + number(largest, "%.4f");
      if (bounded) {
        furnace += largest <= 1.0 + 1e-3 ? " <= 1 (amplitude bounded: as it must be)"
                                         : " > 1 although the amplitude is bounded (quadrature error?)";
      } else {
        furnace += std::string(" (amplitude not bounded by 1: ") +
                   (largest > 1.0 ? "the lobe reflects more than it receives)" : "still <= 1)");
      }
      out.notes.push_back(furnace);
      out.bytes = albedo_csv(rows, out.notes);
      out.media_type = "text/csv";
      out.extension = ".csv";
      break;
    }
    case ExportTarget::brdf_explorer: {
      out.bytes = brdf_explorer_document(brdf, source);
      out.media_type = "text/plain";
      out.extension = ".brdf";
      out.notes.push_back("BRDF Explorer shader of the fitted model itself (mixtures and g as "
                          "constant arrays, interpolated as brdfmap does; 32-bit floats)");
      break;
    }
    case ExportTarget::rgl:
    case ExportTarget::rgl_spectral: {
      const bool isotropic = fit_is_isotropic(brdf);
      RglWriteOptions options = rgl_default_options(isotropic);
      options.spectral = target == ExportTarget::rgl_spectral;
      out.bytes = rgl_bytes(brdf, isotropic, "brdfmap fit of " + source, options);
      out.media_type = "application/octet-stream";
      out.extension = ".bsdf";
      out.notes.push_back(std::string("RGL tensor file of the fitted model itself (") +
                          (isotropic ? "isotropic" : "anisotropic") + ", " +
                          (options.spectral ? "spectral: for pbrt-v4's measured material and "
                                              "Mitsuba 3's measured plugin in a spectral variant)"
                                            : "RGB: for Mitsuba 3's measured plugin in an RGB "
                                              "variant; pbrt-v4 reads the rgl-spectral export)"));
      break;
    }
  }
  return out;
}

}  // namespace brdfmap
