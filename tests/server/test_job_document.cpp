// The job resource written as text (server/daemon/routes/job_document.h) against the same
// document built as an nlohmann::json tree and dumped, which is how the service wrote it
// before: byte for byte, for every optional part and for strings that need escapes.
#include <catch2/catch.hpp>

#include <cmath>
#include <limits>
#include <nlohmann/json.hpp>

#include "daemon/routes/job_document.h"

using namespace brdfmap::service;
using nlohmann::json;

namespace {

/// The tree the service built (one key per field, links from the id, result parsed).
json reference_document(const JobSnapshot& job, const std::string* result) {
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
                       {"objective", std::isfinite(job.progress->objective)
                                         ? json(job.progress->objective)
                                         : json(nullptr)},
                       {"fraction", job.progress->fraction}};
  }
  if (result) doc["result"] = json::parse(*result);
  return doc;
}

std::string written(const JobSnapshot& job, const std::string* result = nullptr) {
  std::string out;
  append_job_document(out, job, result);
  return out;
}

JobSnapshot queued_job() {
  JobSnapshot job;
  job.record.id = "0123456789abcdef";
  job.record.status = JobStatus::queued;
  job.record.source_name = "paint";
  job.record.format = "csv";
  job.record.encoding = "linear";
  job.record.content_type = "text/csv";
  job.record.upload_bytes = 380701;
  job.record.created_at = "2026-12-24T18:43:48.004Z";
  return job;
}

}  // namespace

TEST_CASE("a queued job is written as the tree dumps it", "[job_document]") {
  const JobSnapshot job = queued_job();
  CHECK(written(job) == reference_document(job, nullptr).dump());
  // Not a tautology of the empty case: an options object with keys in map order.
  JobSnapshot with_options = job;
  with_options.record.options = {{"quality", "standard"}, {"M", "8"}, {"density", "elliptical"}};
  CHECK(written(with_options) == reference_document(with_options, nullptr).dump());
}

TEST_CASE("a running job with progress, NaN and finite objectives", "[job_document]") {
  JobSnapshot job = queued_job();
  job.record.status = JobStatus::running;
  job.record.started_at = "2026-12-24T18:43:49.000Z";
  job.record.attempts = 2;
  job.progress = JobProgress{"em", 3, 17, std::numeric_limits<double>::quiet_NaN(), 0.4375};
  CHECK(written(job) == reference_document(job, nullptr).dump());
  job.progress->objective = -12345.678901234567;
  job.progress->fraction = 1.0 / 3.0;
  CHECK(written(job) == reference_document(job, nullptr).dump());
}

TEST_CASE("a finished job with its error, duration and result", "[job_document]") {
  JobSnapshot job = queued_job();
  job.record.status = JobStatus::succeeded;
  job.record.started_at = "2026-12-24T18:43:49.000Z";
  job.record.finished_at = "2026-12-24T18:43:50.125Z";
  job.record.duration_seconds = 1.1250000000000002;
  job.record.attempts = 1;
  // A result document as a store returns it: indented, keys unsorted, exponents.
  const std::string stored = "{\n  \"version\": 3,\n  \"fit\": {\"rho_d\": [0.1, 2e-7, 1.5E+3],"
                             " \"name\": \"caf\\u00e9\"},\n  \"aic\": -1.0e-300\n}";
  const std::string compact = compact_json_text(stored);
  CHECK(compact == json::parse(stored).dump());
  CHECK(written(job, &compact) == reference_document(job, &stored).dump());
  job.record.status = JobStatus::failed;
  job.record.error = "no sample above the horizon";
  CHECK(written(job) == reference_document(job, nullptr).dump());
  CHECK_THROWS_AS(compact_json_text("{\"open\": "), json::parse_error);
}

TEST_CASE("strings that need escapes or hold UTF-8 are written as nlohmann writes them",
          "[job_document]") {
  JobSnapshot job = queued_job();
  for (const std::string& name : {std::string("a \"quoted\" name"), std::string("back\\slash"),
                                 std::string("tab\tnew\nline\x01\x1f"), std::string("del\x7f"),
                                 std::string("caf\xc3\xa9 \xe6\x9d\xb1"), std::string("")}) {
    job.record.source_name = name;
    job.record.error = name;
    job.record.id = name;  // the links are made from it
    job.record.options = {{name.empty() ? "k" : name, name}};
    CHECK(written(job) == reference_document(job, nullptr).dump());
    std::string out;
    append_json_string(out, name);
    CHECK(out == json(name).dump());
  }
  job.record.id = "0123456789abcdef";
  // Invalid UTF-8 is refused as the tree's dump() refuses it (the service answers 500, as before).
  job.record.source_name = "bad \xff byte";
  CHECK_THROWS_AS(written(job), json::type_error);
}
