// GET /v1/fits/{id}/export?to=NAME: a finished fit for renderers (core/export/fit_export.h),
// the same bytes `brdfmap export` writes.
// The core header first: Eigen must be parsed before httplib's macros are defined.
#include "export/fit_export.h"

#include "daemon/service.h"

#include "daemon/http/http_params.h"
#include "daemon/http/problem.h"

namespace brdfmap::service {

namespace {

/// The notes and bytes of an export of fit `id`, made now, and put into `cache` as `key` (with
/// the other stand-in materials, made by the same fit) unless too large to be kept.
std::pair<std::string, std::string> make_export(RenderCache& cache, const FittedModel& model,
                                                const std::string& id, ExportTarget target,
                                                const std::string& key) {
  auto joined = [](const ExportOutput& output) {
    std::string text;
    for (const auto& note : output.notes) text += (text.empty() ? "" : "; ") + note;
    return text;
  };
  std::pair<std::string, std::string> notes_and_bytes;
  if (is_stand_in(target)) {
    // One stand-in fit makes all three materials: keep them all, so asking for the next
    // renderer's costs nothing.
    for (const auto& [material, output] : stand_in_exports(*model.brdf, "fit " + id)) {
      const std::string output_notes = joined(output);
      const std::string name = to_string(material);
      if (material == target) notes_and_bytes = {output_notes, output.bytes};
      cache.put(id + "|export|" + name, output_notes + "\n" + output.bytes);
    }
    return notes_and_bytes;
  }
  ExportOutput output = export_fit(*model.brdf, target, "fit " + id);
  notes_and_bytes = {joined(output), std::move(output.bytes)};
  // Why not the MERL table and the RGL file: 35 MB (and an anisotropic .bsdf's tens of MB)
  // would push every preview out of the cache.
  if (target != ExportTarget::merl && target != ExportTarget::rgl &&
      target != ExportTarget::rgl_spectral) {
    cache.put(key, notes_and_bytes.first + "\n" + notes_and_bytes.second);
  }
  return notes_and_bytes;
}

/// A cached export: one entry holds the notes and the bytes, so the notes cannot be evicted
/// without the bytes. Null bytes when `key` is not cached.
RenderFlights::Rendered cached_export(RenderCache& cache, const std::string& key) {
  RenderFlights::Rendered found;
  if (auto cached = cache.get(key)) {
    const auto newline = cached->find('\n');
    found.notes = cached->substr(0, newline);
    found.bytes = std::make_shared<const std::string>(cached->substr(newline + 1));
  }
  return found;
}

}  // namespace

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
  // Made once for all the requests of the same export that arrive while it is made (the other
  // requests wait without a render slot, export_flights_), then sent from one shared buffer.
  const auto make = [this, &model, &id, target, &key]() -> RenderFlights::Rendered {
    // Again: a flight that ended just before may have filled the cache.
    RenderFlights::Rendered made = cached_export(render_cache_, key);
    if (made.bytes) return made;
    // A MERL table (35 MB) is held while it is sent: its send slot first (send_body), held by
    // the table for as long as any request that shared it sends it.
    if (target == ExportTarget::merl) made.send_slot = send_slot(kHugeBodyBytes);
    // Made on the render threads; the cache is filled there (it may outlive this request).
    auto notes_and_bytes = render_off_thread([this, model, id, target, key] {
      return make_export(render_cache_, *model, id, target, key);
    });
    made.notes = std::move(notes_and_bytes.first);
    made.bytes = std::make_shared<const std::string>(std::move(notes_and_bytes.second));
    // An RGL file of tens of MB: its send slot is the buffer's too, as a MERL table's, so the
    // requests that share the buffer hold one slot between them.
    if (!made.send_slot && made.bytes->size() >= kLargeBodyBytes) {
      made.send_slot = send_slot(made.bytes->size());
    }
    return made;
  };
  RenderFlights::Rendered made = cached_export(render_cache_, key);
  if (!made.bytes) {
    try {
      made = export_flights_.run(key, make, &Service::outcome_is_shared,
                                 [] { return head_limits_client_gone(); });
    } catch (const FlightAbandoned& e) {
      throw ApiError(503, "client-gone", std::string(e.what()) + "; nothing is delivered");
    }
  }
  std::string type, extension;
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
  res.set_header("X-Export-Notes", made.notes);
  // Streamed from one buffer (send_body): a MERL table is 35 MB.
  send_body(req, res, std::move(made.bytes), type, "", std::move(made.send_slot));
}

}  // namespace brdfmap::service
