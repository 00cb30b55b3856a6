// The handlers of Service: parse the request, call the job manager or fit_backend, serialise.
#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <sstream>

#include "daemon/http_params.h"
#include "daemon/problem.h"
#include "daemon/service.h"
#include "math/errors.h"

namespace brdfmap::service {
namespace {

using nlohmann::json;

bool is_job_id(const std::string& id) {
  return id.size() == 16 && id.find_first_not_of("0123456789abcdef") == std::string::npos;
}

std::string path_id(const httplib::Request& req) {
  const std::string id = req.matches.size() > 1 ? std::string(req.matches[1]) : std::string();
  if (!is_job_id(id)) {
    throw ApiError(404, "not-found",
                   "no fit with id '" + id.substr(0, 40) + "' (ids are 16 hex digits)");
  }
  return id;
}

std::string trim(const std::string& text) {
  std::size_t begin = 0, end = text.size();
  while (begin < end && std::isspace(static_cast<unsigned char>(text[begin]))) ++begin;
  while (end > begin && std::isspace(static_cast<unsigned char>(text[end - 1]))) --end;
  return text.substr(begin, end - begin);
}

std::vector<std::string> split(const std::string& text, char separator) {
  std::vector<std::string> parts;
  std::string part;
  std::istringstream in(text);
  while (std::getline(in, part, separator)) parts.push_back(part);
  if (!text.empty() && text.back() == separator) parts.emplace_back();
  return parts;
}

/// `Prefer: wait=N` (RFC 7240): seconds to wait, 0 when absent; capped at 60.
int preferred_wait(const httplib::Request& req) {
  int wait = 0;
  for (const auto& token : split(req.get_header_value("Prefer"), ',')) {
    const std::string t = trim(token);
    if (t.compare(0, 5, "wait=") == 0) {
      double seconds = 0.0;
      if (!parse_finite(t.substr(5), &seconds) || seconds < 0) {
        throw ApiError(400, "invalid-header", "Prefer: wait=N expects N >= 0 seconds");
      }
      // Why 60: a waiting request holds a connection thread.
      wait = static_cast<int>(std::min(60.0, std::floor(seconds)));
    }
  }
  return wait;
}

std::string format_number(double value) {
  char text[32];
  std::snprintf(text, sizeof text, "%.9g", value);
  return text;
}

std::string canonical_number(double value) {
  char text[32];
  std::snprintf(text, sizeof text, "%.17g", value);
  return text;
}

/// Reads evaluate's CSV body: header theta_i,phi_i,theta_o,phi_o, then 4 numbers per row.
std::vector<std::array<double, 4>> parse_direction_csv(const std::string& body,
                                                       std::size_t max_rows) {
  std::vector<std::array<double, 4>> directions;
  std::istringstream in(body);
  std::string line;
  int line_number = 0;
  bool header_seen = false;
  while (std::getline(in, line)) {
    ++line_number;
    if (const auto hash = line.find('#'); hash != std::string::npos) line.resize(hash);
    line = trim(line);
    if (line.empty()) continue;
    const auto fields = split(line, ',');
    if (!header_seen) {
      std::string header;
      for (const auto& f : fields) {
        std::string name = trim(f);
        std::transform(name.begin(), name.end(), name.begin(),
                       [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
        header += (header.empty() ? "" : ",") + name;
      }
      if (header != "theta_i,phi_i,theta_o,phi_o") {
        throw ApiError(400, "bad-directions",
                       "directions, line " + std::to_string(line_number) +
                           ": expected the header 'theta_i,phi_i,theta_o,phi_o'");
      }
      header_seen = true;
      continue;
    }
    if (fields.size() != 4) {
      throw ApiError(400, "bad-directions",
                     "directions, line " + std::to_string(line_number) + ": expected 4 fields, got " +
                         std::to_string(fields.size()));
    }
    std::array<double, 4> d{};
    for (int k = 0; k < 4; ++k) {
      if (!parse_finite(trim(fields[k]), &d[k])) {
        throw ApiError(400, "bad-directions",
                       "directions, line " + std::to_string(line_number) + ", field " +
                           std::to_string(k + 1) + ": expected a number (degrees)");
      }
    }
    if (d[0] < 0 || d[0] > 90 || d[2] < 0 || d[2] > 90) {
      throw ApiError(400, "bad-directions",
                     "directions, line " + std::to_string(line_number) +
                         ": theta_i and theta_o must lie in [0, 90] degrees");
    }
    directions.push_back(d);
    if (directions.size() > max_rows) {
      throw ApiError(413, "too-many-rows",
                     "at most " + std::to_string(max_rows) + " directions per request");
    }
  }
  if (!header_seen) {
    throw ApiError(400, "bad-directions",
                   "directions: empty body; expected the header 'theta_i,phi_i,theta_o,phi_o'");
  }
  return directions;
}

std::vector<std::array<double, 4>> parse_direction_json(const std::string& body,
                                                        std::size_t max_rows) {
  json doc;
  try {
    doc = json::parse(body);
  } catch (const json::parse_error& e) {
    throw ApiError(400, "bad-json", std::string("directions: invalid JSON at byte ") +
                                        std::to_string(e.byte) + ": expected a JSON object");
  } catch (const json::exception& e) {
    // Why: a number beyond the double range (1e999) is out_of_range, not parse_error.
    throw ApiError(400, "bad-json", std::string("directions: invalid JSON: ") + e.what());
  }
  if (!doc.is_object() || !doc.contains("directions") || !doc["directions"].is_array()) {
    throw ApiError(400, "bad-directions", "directions: expected {\"directions\": [[theta_i, phi_i, theta_o, phi_o], ...]}");
  }
  for (const auto& [key, value] : doc.items()) {
    (void)value;
    if (key != "directions") {
      throw ApiError(400, "bad-directions", "directions: unknown field '" + key + "'");
    }
  }
  const json& rows = doc["directions"];
  if (rows.size() > max_rows) {
    throw ApiError(413, "too-many-rows", "at most " + std::to_string(max_rows) + " directions per request");
  }
  std::vector<std::array<double, 4>> directions;
  directions.reserve(rows.size());
  for (std::size_t i = 0; i < rows.size(); ++i) {
    const json& row = rows[i];
    if (!row.is_array() || row.size() != 4) {
      throw ApiError(400, "bad-directions",
                     "directions[" + std::to_string(i) + "]: expected an array of 4 numbers");
    }
    std::array<double, 4> d{};
    for (int k = 0; k < 4; ++k) {
      if (!row[k].is_number() || !std::isfinite(row[k].get<double>())) {
        throw ApiError(400, "bad-directions", "directions[" + std::to_string(i) + "][" +
                                                  std::to_string(k) + "]: expected a number");
      }
      d[k] = row[k].get<double>();
    }
    if (d[0] < 0 || d[0] > 90 || d[2] < 0 || d[2] > 90) {
      throw ApiError(400, "bad-directions", "directions[" + std::to_string(i) +
                                                "]: theta_i and theta_o must lie in [0, 90] degrees");
    }
    directions.push_back(d);
  }
  return directions;
}

/// `THETA,PHI[,R,G,B[,OMEGA]]` in degrees.
DirectionalLight parse_light(const std::string& text, std::size_t index) {
  const auto fields = split(text, ',');
  std::vector<double> values;
  bool numbers_ok = true;
  for (const auto& f : fields) {
    double v = 0.0;
    numbers_ok = numbers_ok && parse_finite(trim(f), &v);
    values.push_back(v);
  }
  const bool count_ok = values.size() == 2 || values.size() == 5 || values.size() == 6;
  if (!count_ok || !numbers_ok) {
    throw ApiError(400, "invalid-parameter",
                   "light #" + std::to_string(index + 1) + " '" + text.substr(0, 64) +
                       "': expected THETA,PHI[,R,G,B[,OMEGA]] (degrees, numbers)");
  }
  const Rgb radiance = values.size() >= 5 ? Rgb{values[2], values[3], values[4]} : Rgb{1.0, 1.0, 1.0};
  const double omega = values.size() == 6 ? values[5] : 1.0;
  try {
    return directional_light_from_degrees(values[0], values[1], radiance, omega);
  } catch (const InvalidArgument& e) {
    throw ApiError(400, "invalid-parameter",
                   "light #" + std::to_string(index + 1) + ": " + e.what());
  }
}

void send_bytes(const httplib::Request& req, httplib::Response& res, const std::string& bytes,
                const std::string& content_type) {
  const std::string etag = "\"" + fnv1a_hex(bytes) + "\"";
  res.set_header("ETag", etag);
  if (req.get_header_value("If-None-Match") == etag) {
    res.status = 304;
    return;
  }
  res.status = 200;
  res.set_content(bytes, content_type.c_str());
}

}  // namespace

json Service::job_json(const JobSnapshot& job, bool with_result) const {
  const JobRecord& r = job.record;
  const std::string self = "/v1/fits/" + r.id;
  json doc = {
      {"id", r.id},
      {"status", to_string(r.status)},
      {"source",
       {{"name", r.source_name},
        {"format", r.format},
        {"encoding", r.encoding},
        {"bytes", r.upload_bytes},
        {"content_type", r.content_type}}},
      {"options", r.options},
      {"created_at", r.created_at},
      {"attempts", r.attempts},
      {"links",
       {{"self", self},
        {"table", self + "/table"},
        {"evaluate", self + "/evaluate"},
        {"preview", self + "/preview.png"},
        {"preview_exr", self + "/preview.exr"},
        {"distribution_plot", self + "/plots/distribution.png"},
        {"slices_plot", self + "/plots/slices.png"}}},
  };
  if (!r.started_at.empty()) doc["started_at"] = r.started_at;
  if (!r.finished_at.empty()) {
    doc["finished_at"] = r.finished_at;
    doc["duration_seconds"] = r.duration_seconds;
  }
  if (!r.error.empty()) doc["error"] = r.error;
  if (job.progress) {
    doc["progress"] = {{"stage", job.progress->stage},
                       {"outer_iteration", job.progress->outer_iteration},
                       {"iteration", job.progress->inner_iteration},
                       {"objective", std::isfinite(job.progress->objective) ? json(job.progress->objective) : json(nullptr)},
                       {"fraction", job.progress->fraction}};
  }
  if (with_result && is_finished(r.status) && r.status != JobStatus::cancelled) {
    if (const auto text = jobs_->result_json(r.id)) {
      try {
        doc["result"] = json::parse(*text);
      } catch (const std::exception& e) {
        logger_->warn("job {}: result.json is unreadable: {}", r.id, e.what());
      }
    }
  }
  return doc;
}

void Service::handle_create_fit(const httplib::Request& req, httplib::Response& res,
                                const std::string& body) {
  std::vector<std::string> allowed = {"format", "encoding", "name"};
  for (const auto& n : fit_option_names()) allowed.push_back(n);
  check_query(req, allowed);

  const std::string type = media_type(req);
  UploadFormat format;
  format.format = query_text(req, "format", "auto");
  format.encoding = query_text(req, "encoding", "linear");
  format.source_name = query_text(req, "name", "upload");
  if (format.source_name.empty() || format.source_name.size() > 200) {
    throw ApiError(400, "invalid-parameter", "query parameter 'name': expected 1-200 characters");
  }
  if (type == "text/csv" || type == "application/json") {
    const std::string implied = type == "text/csv" ? "csv" : "json";
    if (format.format != "auto" && format.format != implied) {
      throw ApiError(400, "invalid-parameter",
                     "format '" + format.format + "' contradicts Content-Type " + type +
                         "; use application/octet-stream with ?format=");
    }
    format.format = implied;
  } else if (type != "application/octet-stream") {
    throw ApiError(415, "unsupported-media-type",
                   (type.empty() ? std::string("no Content-Type") : "Content-Type '" + type + "'") +
                       ": expected text/csv, application/json or application/octet-stream");
  }
  if (stopping_) {
    throw ApiError(503, "stopping", "the service is stopping; retry shortly", {{"Retry-After", "5"}});
  }
  if (body.empty()) throw ApiError(400, "bad-table", format.source_name + ": the body is empty");

  std::map<std::string, std::string> options;
  for (const auto& n : fit_option_names()) {
    if (req.has_param(n.c_str())) options[n] = req.get_param_value(n.c_str());
  }
  fit_options_from_query(options, config_.max_components);  // 400 on a bad option
  const BrdfTable table = parse_upload(body, format);        // 400 on a bad table
  if (table.observed_count() == 0) {
    throw ApiError(400, "bad-table", format.source_name + ": the table has no observed sample");
  }

  const int wait_seconds = preferred_wait(req);
  const std::string key = req.get_header_value("Idempotency-Key");
  if (req.has_header("Idempotency-Key")) {
    const bool printable = !key.empty() && key.size() <= 128 &&
                           std::all_of(key.begin(), key.end(), [](char c) { return c > 0x20 && c < 0x7f; });
    if (!printable) {
      throw ApiError(400, "invalid-header", "Idempotency-Key: expected 1-128 printable ASCII characters");
    }
  }

  JobRecord record;
  record.source_name = format.source_name;
  record.format = format.format;
  record.encoding = format.encoding;
  record.content_type = type;
  record.upload_bytes = body.size();
  record.options = options;
  record.idempotency_key = key;
  std::string fingerprint = format.format + "\n" + format.encoding + "\n" + format.source_name;
  for (const auto& [name, value] : options) fingerprint += "\n" + name + "=" + value;
  record.request_hash = fnv1a_hex(body) + fnv1a_hex(fingerprint);

  JobManager::Submitted submitted = jobs_->submit(record, body);
  JobSnapshot job = submitted.job;
  if (wait_seconds > 0 && !is_finished(job.record.status)) {
    if (auto done = jobs_->wait_finished(job.record.id, std::chrono::seconds(wait_seconds))) {
      job = *done;
    }
    res.set_header("Preference-Applied", "wait=" + std::to_string(wait_seconds));
  }
  if (submitted.replayed) res.set_header("Idempotent-Replayed", "true");
  const std::string location = "/v1/fits/" + job.record.id;
  res.set_header("Location", location);
  res.status = (submitted.replayed || is_finished(job.record.status)) ? 200 : 202;
  res.set_content(job_json(job, true).dump(), "application/json");
}

void Service::handle_list_fits(const httplib::Request& req, httplib::Response& res) {
  check_query(req, {"status", "limit"});
  const std::string status =
      query_choice(req, "status", "", {"", "queued", "running", "succeeded", "failed", "cancelled"});
  const int limit = query_integer(req, "limit", 100, 1, 1000);
  json fits = json::array();
  for (const auto& job : jobs_->list()) {
    if (!status.empty() && status != to_string(job.record.status)) continue;
    if (static_cast<int>(fits.size()) >= limit) break;
    fits.push_back(job_json(job, false));
  }
  res.set_content(json{{"fits", fits}}.dump(), "application/json");
}

void Service::handle_get_fit(const httplib::Request& req, httplib::Response& res) {
  check_query(req, {});
  const std::string id = path_id(req);
  const auto job = jobs_->get(id);
  if (!job) throw ApiError(404, "not-found", "no fit with id '" + id + "'");
  res.set_content(job_json(*job, true).dump(), "application/json");
}

void Service::handle_delete_fit(const httplib::Request& req, httplib::Response& res) {
  check_query(req, {});
  const std::string id = path_id(req);
  JobSnapshot cancelled;
  switch (jobs_->cancel_or_remove(id, &cancelled)) {
    case JobManager::DeleteOutcome::not_found:
      throw ApiError(404, "not-found", "no fit with id '" + id + "'");
    case JobManager::DeleteOutcome::cancelled:
      res.set_content(job_json(cancelled, false).dump(), "application/json");
      return;
    case JobManager::DeleteOutcome::removed:
      forget_job(id);
      res.status = 204;
      return;
  }
}

std::shared_ptr<const FittedModel> Service::fitted_model(const std::string& id) {
  {
    std::lock_guard<std::mutex> lock(models_mutex_);
    if (const auto it = models_.find(id); it != models_.end()) return it->second;
  }
  const auto job = jobs_->get(id);
  if (!job) throw ApiError(404, "not-found", "no fit with id '" + id + "'");
  if (job->record.status != JobStatus::succeeded) {
    throw ApiError(409, "fit-not-ready",
                   "fit " + id + " is " + to_string(job->record.status) +
                       "; results exist only for succeeded fits");
  }
  const auto text = jobs_->result_json(id);
  if (!text) throw std::runtime_error("fit " + id + ": result.json is missing");
  auto model = load_fitted_model(*text);
  std::lock_guard<std::mutex> lock(models_mutex_);
  // Why bounded: each model holds shadowing tables; keep the recently used ones only.
  if (models_.size() >= 32) models_.erase(models_.begin());
  models_[id] = model;
  return model;
}

std::shared_ptr<const BrdfTable> Service::measured_table(const std::string& id) {
  {
    std::lock_guard<std::mutex> lock(models_mutex_);
    if (const auto it = tables_.find(id); it != tables_.end()) return it->second;
  }
  const auto job = jobs_->get(id);
  if (!job) throw ApiError(404, "not-found", "no fit with id '" + id + "'");
  UploadFormat format;
  format.format = job->record.format;
  format.encoding = job->record.encoding;
  format.source_name = job->record.source_name;
  auto table = std::make_shared<const BrdfTable>(parse_upload(jobs_->upload(id), format));
  std::lock_guard<std::mutex> lock(models_mutex_);
  // Why 4: a MERL table is about 80 MB in memory.
  if (tables_.size() >= 4) tables_.erase(tables_.begin());
  tables_[id] = table;
  return table;
}

void Service::forget_job(const std::string& id) {
  {
    std::lock_guard<std::mutex> lock(models_mutex_);
    models_.erase(id);
    tables_.erase(id);
  }
  render_cache_.erase_prefix(id + "|");
}

void Service::handle_table(const httplib::Request& req, httplib::Response& res) {
  check_query(req, {"format", "theta_step", "phi_step", "theta_max"});
  const std::string id = path_id(req);
  const std::string format = query_choice(req, "format", "csv", {"csv", "json", "utia"});
  GridRequest grid;
  if (format == "utia") {
    // The UTIA layout is fixed; other steps cannot be written as a .bin file.
    grid = GridRequest{15.0, 7.5, 75.0};
    if (query_number(req, "theta_step", 15.0, 0.5, 90) != 15.0 ||
        query_number(req, "phi_step", 7.5, 0.5, 360) != 7.5 ||
        query_number(req, "theta_max", 75.0, 0, 90) != 75.0) {
      throw ApiError(400, "invalid-parameter",
                     "format=utia has the fixed grid theta_step=15, phi_step=7.5, theta_max=75");
    }
  } else {
    grid.theta_step = query_number(req, "theta_step", 15.0, 0.5, 90);
    grid.phi_step = query_number(req, "phi_step", 15.0, 0.5, 360);
    grid.theta_max = query_number(req, "theta_max", 75.0, 0, 90);
  }
  const double thetas = std::floor(grid.theta_max / grid.theta_step + 1e-9) + 1;
  const double phis = std::ceil(360.0 / grid.phi_step - 1e-9);
  // Why: a tiny step would ask for billions of samples; 2 million is 8x the UTIA grid.
  if (thetas * thetas * phis * phis > 2e6) {
    throw ApiError(400, "invalid-parameter",
                   "the grid would have " + format_number(thetas * thetas * phis * phis) +
                       " samples; at most 2000000 (increase theta_step or phi_step)");
  }
  const auto model = fitted_model(id);
  const std::string key = id + "|table|" + format + "|" + canonical_number(grid.theta_step) + "|" +
                          canonical_number(grid.phi_step) + "|" + canonical_number(grid.theta_max);
  std::string bytes;
  if (auto cached = render_cache_.get(key)) {
    bytes = std::move(*cached);
  } else {
    bytes = reconstructed_table(*model, format, grid);
    render_cache_.put(key, bytes);
  }
  const std::string type = format == "csv"    ? "text/csv"
                           : format == "json" ? "application/json"
                                              : "application/octet-stream";
  if (format == "utia") {
    res.set_header("Content-Disposition", "attachment; filename=\"" + id + ".bin\"");
  }
  send_bytes(req, res, bytes, type);
}

void Service::handle_evaluate(const httplib::Request& req, httplib::Response& res,
                              const std::string& body) {
  check_query(req, {});
  const std::string id = path_id(req);
  const std::string type = media_type(req);
  if (type != "text/csv" && type != "application/json") {
    throw ApiError(415, "unsupported-media-type",
                   "evaluate expects text/csv or application/json, got '" + type + "'");
  }
  const std::size_t max_rows = 1000000;
  const auto model = fitted_model(id);
  const auto directions = type == "text/csv" ? parse_direction_csv(body, max_rows)
                                             : parse_direction_json(body, max_rows);
  const auto values = evaluate_model(*model, directions);
  if (type == "text/csv") {
    std::string out = "theta_i,phi_i,theta_o,phi_o,r,g,b\n";
    for (std::size_t i = 0; i < values.size(); ++i) {
      for (double d : directions[i]) out += format_number(d) + ",";
      out += format_number(values[i][0]) + "," + format_number(values[i][1]) + "," +
             format_number(values[i][2]) + "\n";
    }
    res.set_content(out, "text/csv");
  } else {
    json rows = json::array();
    for (const auto& v : values) rows.push_back({v[0], v[1], v[2]});
    res.set_content(json{{"values", rows}}.dump(), "application/json");
  }
}

void Service::handle_preview(const httplib::Request& req, httplib::Response& res, bool exr) {
  if (exr) {
    check_query(req, {"light", "size", "tangent", "source"}, {"light"});
  } else {
    check_query(req, {"light", "size", "tangent", "source", "exposure"}, {"light"});
  }
  const std::string id = path_id(req);
  PreviewRequest preview;
  preview.exr = exr;
  const std::vector<std::string> light_texts = query_values(req, "light");
  const std::size_t light_count = light_texts.size();
  if (light_count > static_cast<std::size_t>(config_.max_lights)) {
    throw ApiError(400, "invalid-parameter",
                   "at most " + std::to_string(config_.max_lights) + " lights (--max-lights), got " +
                       std::to_string(light_count));
  }
  std::string key = id + "|preview|" + (exr ? "exr" : "png");
  for (std::size_t i = 0; i < light_count; ++i) {
    preview.lights.push_back(parse_light(light_texts[i], i));
  }
  if (preview.lights.empty()) preview.lights.push_back(directional_light_from_degrees(0.0, 0.0));
  for (const auto& light : preview.lights) {
    key += "|" + canonical_number(light.direction.x) + "," + canonical_number(light.direction.y) +
           "," + canonical_number(light.direction.z) + "," + canonical_number(light.radiance[0]) +
           "," + canonical_number(light.radiance[1]) + "," + canonical_number(light.radiance[2]) +
           "," + canonical_number(light.solid_angle);
  }
  preview.size = query_integer(req, "size", std::min(256, config_.max_preview_px), 8,
                               config_.max_preview_px);
  preview.tangent_degrees = query_number(req, "tangent", 0.0, -360.0, 360.0);
  preview.source = query_choice(req, "source", "fitted", {"measured", "fitted", "compare"});
  preview.exposure = exr ? 0.0 : query_number(req, "exposure", 0.0, -64.0, 64.0);
  key += "|" + std::to_string(preview.size) + "|" + canonical_number(preview.tangent_degrees) +
         "|" + preview.source + "|" + canonical_number(preview.exposure);

  const auto model = fitted_model(id);
  std::string bytes;
  if (auto cached = render_cache_.get(key)) {
    bytes = std::move(*cached);
  } else {
    std::shared_ptr<const BrdfTable> measured;
    if (preview.source != "fitted") measured = measured_table(id);
    bytes = render_preview(*model, measured.get(), preview);
    render_cache_.put(key, bytes);
  }
  send_bytes(req, res, bytes, exr ? "image/x-exr" : "image/png");
}

void Service::handle_plot(const httplib::Request& req, httplib::Response& res,
                          const std::string& kind) {
  check_query(req, {"size"});
  const std::string id = path_id(req);
  const int size = query_integer(req, "size", std::min(512, config_.max_preview_px), 64,
                                 config_.max_preview_px);
  const auto model = fitted_model(id);
  const std::string key = id + "|plot|" + kind + "|" + std::to_string(size);
  std::string bytes;
  if (auto cached = render_cache_.get(key)) {
    bytes = std::move(*cached);
  } else {
    const auto measured = measured_table(id);
    bytes = render_plot(*model, *measured, kind, size);
    render_cache_.put(key, bytes);
  }
  send_bytes(req, res, bytes, "image/png");
}

void Service::handle_livez(const httplib::Request& req, httplib::Response& res) {
  check_query(req, {});
  res.set_content(json{{"status", "ok"}, {"version", BRDFMAP_VERSION}}.dump(), "application/json");
}

void Service::handle_readyz(const httplib::Request& req, httplib::Response& res) {
  check_query(req, {});
  if (!ready_ || stopping_) {
    throw ApiError(503, "not-ready", stopping_ ? "the service is stopping" : "the service is starting",
                   {{"Retry-After", "1"}});
  }
  if (!store_.writable()) {
    throw ApiError(503, "not-ready", "the data directory is not writable", {{"Retry-After", "5"}});
  }
  res.set_content(json{{"status", "ready"},
                       {"version", BRDFMAP_VERSION},
                       {"queue_depth", jobs_->queue_depth()}}
                      .dump(),
                  "application/json");
}

void Service::handle_metrics(const httplib::Request& req, httplib::Response& res) {
  check_query(req, {});
  MetricGauges gauges;
  gauges.queue_depth = jobs_->queue_depth();
  gauges.fits_running = jobs_->running_count();
  gauges.render_cache_bytes = render_cache_.bytes();
  gauges.jobs_stored = jobs_->list().size();
  res.set_content(metrics_.render(gauges), "text/plain; version=0.0.4");
}

}  // namespace brdfmap::service
