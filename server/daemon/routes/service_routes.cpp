// The handlers of Service for the job resources and the probes: parse the request, call the
// job manager, serialise. Result handlers (tables, evaluation, images) are in result_routes.cpp.
#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <sstream>

#include "daemon/service.h"

#include "daemon/jobs/fit_upload.h"
#include "daemon/http/head_limits.h"
#include "daemon/http/http_params.h"
#include "daemon/http/problem.h"
#include "daemon/routes/job_document.h"
#include "formats/number_text.h"
#include "math/errors.h"
#include "openapi_yaml.h"

namespace brdfmap::service {
namespace {

using nlohmann::json;

int preferred_wait(const httplib::Request& req) {
  int wait = 0;
  for (const auto& token : split(header_as_sent(req, "Prefer"), ',')) {
    const std::string t(trim(token));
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

}  // namespace

std::string Service::job_json(const JobSnapshot& job,
                              const std::optional<std::string>& result_json) const {
  const JobRecord& r = job.record;
  std::optional<std::string> result;
  if (result_json && is_finished(r.status) && r.status != JobStatus::cancelled) {
    try {
      result = compact_result(r.id, *result_json);
    } catch (const std::exception& e) {
      logger_->warn("job {}: result.json is unreadable: {}", r.id, e.what());
    }
  }
  std::string out;
  append_job_document(out, job, result ? &*result : nullptr);
  return out;
}

std::string Service::compact_result(const std::string& job_id, const std::string& document) const {
  {
    std::lock_guard<std::mutex> lock(results_mutex_);
    const auto it = compact_results_.find(job_id);
    if (it != compact_results_.end() && it->second.first == document) return it->second.second;
  }
  std::string compact = compact_json_text(document);
  std::lock_guard<std::mutex> lock(results_mutex_);
  // Why bounded: a few documents of the jobs being watched; any other is compacted again.
  if (compact_results_.size() >= 64 && !compact_results_.count(job_id)) {
    compact_results_.erase(compact_results_.begin());
  }
  compact_results_[job_id] = {document, compact};
  return compact;
}

void Service::handle_create_fit(const httplib::Request& req, httplib::Response& res,
                                const std::string& body) {
  if (stopping_) {
    throw ApiError(503, "stopping", "the service is stopping; retry shortly", {{"Retry-After", "5"}});
  }
  const FitRequest request = check_fit_request(req, body, config_.max_components);
  const UploadFormat& format = request.format;
  const std::string& type = request.content_type;
  const std::map<std::string, std::string>& options = request.options;
  // The parse (and the body's hash) off this thread, at the render threads' lowered priority:
  // status reads and lists are answered first meanwhile (priority_lane.h). A bad table is
  // still refused here, before anything is stored or acknowledged.
  struct Parsed {
    std::shared_ptr<const BrdfTable> table;
    std::string body_hash;
  };
  const Parsed parsed = upload_off_thread([&body, &format] {
    return Parsed{parse_fit_table(body, format), fnv1a_hex(body)};
  });

  const int wait_seconds = preferred_wait(req);
  // As sent: httplib percent-decodes header values, so "a%41" and "aA" would be one key.
  const std::string key = header_as_sent(req, "Idempotency-Key");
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
  record.request_hash = parsed.body_hash + fnv1a_hex(fingerprint);

  JobQueue::Submitted submitted = jobs_->submit(record, body, parsed.table);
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
  std::optional<std::string> result;
  if (is_finished(job.record.status) && job.record.status != JobStatus::cancelled) {
    try {
      result = jobs_->result_json(job.record.id);
    } catch (const ApiError& e) {
      // Why: the job is stored (acknowledged). A store that cannot read its result just now
      // (--store postgres, the database gone since) must not turn the acknowledgement into a
      // 503 the client would answer by uploading again; the result is one GET away.
      if (e.status() != 503) throw;
    }
  }
  res.set_content(job_json(job, result), "application/json");
}

void Service::handle_list_fits(const httplib::Request& req, httplib::Response& res) {
  check_query(req, {"status", "limit", "after"});
  const std::string status =
      query_choice(req, "status", "", {"", "queued", "running", "succeeded", "failed", "cancelled"});
  const int limit = query_integer(req, "limit", 100, 1, 1000);
  const std::string after = query_text(req, "after", "");
  const bool after_given = req.has_param("after");
  if (after_given && (after.size() != 16 || after.find_first_not_of("0123456789abcdef") != std::string::npos)) {
    throw ApiError(400, "invalid-parameter",
                   "query parameter 'after': expected the id of a fit (16 hex digits), as in the "
                   "'next' link of the previous page");
  }
  const auto page = jobs_->list_page(status, after, static_cast<std::size_t>(limit));
  if (!page) {
    throw ApiError(400, "invalid-parameter",
                   "query parameter 'after': no fit with id '" + after +
                       "' (it was deleted); start again from the first page");
  }
  // {"fits":[...],"links":{"next":...}}, written as nlohmann::json would write it.
  std::string body = "{\"fits\":[";
  body.reserve(page->jobs.size() * 800 + 64);
  for (std::size_t i = 0; i < page->jobs.size(); ++i) {
    if (i > 0) body += ',';
    append_job_document(body, page->jobs[i], nullptr);
  }
  body += ']';
  if (page->more) {
    // Why the id of the last job: the order (newest first) is stable, so the next page starts
    // right after it however many jobs were added in between.
    std::string next = "/v1/fits?limit=" + std::to_string(limit);
    if (!status.empty()) next += "&status=" + status;
    next += "&after=" + page->jobs.back().record.id;
    body += ",\"links\":{\"next\":";
    append_json_string(body, next);
    body += '}';
  }
  body += '}';
  res.set_content(body, "application/json");
}

void Service::handle_get_fit(const httplib::Request& req, httplib::Response& res) {
  check_query(req, {});
  const std::string id = path_fit_id(req);
  const auto found = jobs_->get_with_result(id);
  if (!found) throw ApiError(404, "not-found", "no fit with id '" + id + "'");
  res.set_content(job_json(found->job, found->result_json), "application/json");
}

void Service::handle_delete_fit(const httplib::Request& req, httplib::Response& res) {
  check_query(req, {});
  const std::string id = path_fit_id(req);
  JobSnapshot cancelled;
  switch (jobs_->cancel_or_remove(id, &cancelled)) {
    case JobQueue::DeleteOutcome::not_found:
      throw ApiError(404, "not-found", "no fit with id '" + id + "'");
    case JobQueue::DeleteOutcome::cancelled:
      res.set_content(job_json(cancelled), "application/json");
      return;
    case JobQueue::DeleteOutcome::removed:
      forget_job(id);
      res.status = 204;
      return;
  }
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
  if (const auto reason = jobs_->not_ready_reason()) {
    throw ApiError(503, "not-ready", *reason, {{"Retry-After", "5"}});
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
  gauges.jobs_stored = jobs_->job_count();
  gauges.render_slots_in_use = static_cast<std::size_t>(render_slots_.in_use());
  gauges.render_slots_waiting = static_cast<std::size_t>(render_slots_.waiting());
  gauges.renders_shared = render_flights_.joined();
  gauges.exports_shared = export_flights_.joined();
  gauges.exports_waiting = export_flights_.waiting();
  gauges.upload_slots_in_use = static_cast<std::size_t>(upload_lane_.in_use());
  gauges.upload_slots_waiting = static_cast<std::size_t>(upload_lane_.waiting());
  res.set_content(metrics_.render(gauges), "text/plain; version=0.0.4");
}

void Service::handle_openapi(const httplib::Request& req, httplib::Response& res) {
  check_query(req, {});
  // api/openapi.yaml as it was when the service was built (generated/openapi_yaml.h).
  res.set_content(reinterpret_cast<const char*>(kOpenApiYaml), kOpenApiYaml_size, "application/yaml");
}

}  // namespace brdfmap::service
