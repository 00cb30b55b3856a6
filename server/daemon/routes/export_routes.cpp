// GET /v1/fits/{id}/export?to=NAME: a finished fit for renderers (core/export/fit_export.h),
// the same bytes `brdfmap export` writes.
// The core header first: Eigen must be parsed before httplib's macros are defined.
#include "export/fit_export.h"

#include "daemon/service.h"

#include "daemon/http/http_params.h"
#include "daemon/http/problem.h"

namespace brdfmap::service {

void Service::handle_export(const httplib::Request& req, httplib::Response& res) {
  check_query(req, {"to"});
  const std::string id = path_fit_id(req);
  if (!req.has_param("to")) {
    throw ApiError(400, "invalid-parameter",
                   std::string("query parameter 'to' is required: one of ") + export_target_names());
  }
  const std::string to = query_choice(req, "to", "mitsuba",
                                      {"mitsuba", "pbrt", "materialx", "merl", "albedo", "brdf-explorer",
                                       "rgl", "rgl-spectral"});
  const ExportTarget target = parse_export_target(to);
  const auto model = fitted_model(id);
  const std::string key = id + "|export|" + to;
  std::string bytes, type, notes, extension;
  // A MERL table (35 MB) is held while it is sent: its send slot first (send_body).
  std::shared_ptr<WorkSlots::Lease> sending;
  if (target == ExportTarget::merl) sending = send_slot(kHugeBodyBytes);
  if (auto cached = render_cache_.get(key)) {
    // One entry holds both, so the notes cannot be evicted without the bytes.
    const auto newline = cached->find('\n');
    notes = cached->substr(0, newline);
    bytes = cached->substr(newline + 1);
  } else {
    // Made on the render threads; the cache is filled there (it may outlive this request).
    auto made = render_off_thread([this, model, id, target, key] {
      auto joined = [](const ExportOutput& output) {
        std::string text;
        for (const auto& note : output.notes) text += (text.empty() ? "" : "; ") + note;
        return text;
      };
      std::pair<std::string, std::string> notes_and_bytes;
      if (is_stand_in(target)) {
        // One stand-in fit makes all three materials: keep them all, so asking for the next
        // renderer's costs nothing.
        for (const auto& [material, output] : stand_in_exports(*model->brdf, "fit " + id)) {
          const std::string output_notes = joined(output);
          const std::string name = to_string(material);
          if (material == target) notes_and_bytes = {output_notes, output.bytes};
          render_cache_.put(id + "|export|" + name, output_notes + "\n" + output.bytes);
        }
      } else {
        ExportOutput output = export_fit(*model->brdf, target, "fit " + id);
        notes_and_bytes = {joined(output), std::move(output.bytes)};
        // Why not the MERL table and the RGL file: 35 MB (and an anisotropic .bsdf's tens of
        // MB) would push every preview out of the cache.
        if (target != ExportTarget::merl && target != ExportTarget::rgl &&
            target != ExportTarget::rgl_spectral) {
          render_cache_.put(key, notes_and_bytes.first + "\n" + notes_and_bytes.second);
        }
      }
      return notes_and_bytes;
    });
    notes = std::move(made.first);
    bytes = std::move(made.second);
  }
  switch (target) {
    case ExportTarget::mitsuba: type = "application/xml", extension = ".xml"; break;
    case ExportTarget::pbrt: type = "text/plain", extension = ".pbrt"; break;
    case ExportTarget::materialx: type = "application/xml", extension = ".mtlx"; break;
    case ExportTarget::merl: type = "application/octet-stream", extension = ".binary"; break;
    case ExportTarget::albedo: type = "text/csv", extension = ".csv"; break;
    case ExportTarget::brdf_explorer: type = "text/plain", extension = ".brdf"; break;
    case ExportTarget::rgl:
    case ExportTarget::rgl_spectral: type = "application/octet-stream", extension = ".bsdf"; break;
  }
  res.set_header("Content-Disposition", "attachment; filename=\"" + id + extension + "\"");
  res.set_header("X-Export-Notes", notes);
  // Streamed from one buffer (send_body): a MERL table is 35 MB.
  send_body(req, res, std::make_shared<const std::string>(std::move(bytes)), type, "",
            std::move(sending));
}

}  // namespace brdfmap::service
