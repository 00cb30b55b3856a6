// The exports of a fit, by name: what `brdfmap export --to NAME` and GET /v1/fits/{id}/export
// write. Renderer materials are the GGX stand-in (ggx_approximation.h); merl and albedo are
// computed from the reconstruction itself; brdf-explorer is the fitted model as GLSL
// (brdf_explorer_writer.h); rgl and rgl-spectral are the fitted model as an RGL tensor file
// (rgl_writer.h), RGB (Mitsuba's RGB variants) or spectral (pbrt-v4, Mitsuba's spectral ones).
#pragma once

#include <string>
#include <utility>
#include <vector>

#include "model/fitted_brdf.h"

namespace brdfmap {

enum class ExportTarget { mitsuba, pbrt, materialx, merl, albedo, brdf_explorer, rgl, rgl_spectral };

/// "mitsuba", "pbrt", "materialx", "merl", "albedo", "brdf-explorer", "rgl", "rgl-spectral";
/// InvalidArgument naming
/// them otherwise.
ExportTarget parse_export_target(const std::string& name);
const char* to_string(ExportTarget target);
/// The names parse_export_target accepts, comma-separated.
const char* export_target_names();

struct ExportOutput {
  std::string bytes;
  std::string media_type;  ///< e.g. "application/xml", "text/csv"
  std::string extension;   ///< e.g. ".xml", ".pbrt", ".mtlx", ".binary", ".csv", ".brdf", ".bsdf"
  /// What a user should know, one line each: the stand-in's relRMS, the azimuthal average of
  /// an anisotropic MERL export, the white-furnace result of the albedo table.
  std::vector<std::string> notes;
};

/// True when F_c <= 1 at every angle for every channel (a_c <= 1 and a_c + b_c <= 1): the
/// specular albedo is then physically bounded by 1.
bool amplitude_bounded(const FitParameters& parameters);

/// mitsuba, pbrt and materialx: the materials of the GGX stand-in.
bool is_stand_in(ExportTarget target);

/// The three stand-in exports (mitsuba, pbrt, materialx) from one stand-in fit, which is their
/// whole cost: for a caller that keeps all three (the service's cache).
std::vector<std::pair<ExportTarget, ExportOutput>> stand_in_exports(const FittedBrdf& brdf,
                                                                    const std::string& source);

/// Computes one export. `source` names the fit in the file's comments.
ExportOutput export_fit(const FittedBrdf& brdf, ExportTarget target, const std::string& source);

}  // namespace brdfmap
