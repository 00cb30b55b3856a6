#include "daemon/routes/job_document.h"

#include <cmath>

#include <nlohmann/json.hpp>

namespace brdfmap::service {
namespace {

/// A number as nlohmann::json writes it (shortest round-trip digits; NaN and infinities as
/// null).
void append_number(std::string& out, double value) { out += nlohmann::json(value).dump(); }

/// `"key":` (the keys here are plain ASCII names).
void append_key(std::string& out, const char* key) {
  out += '"';
  out += key;
  out += "\":";
}

/// A link: `open_self` is the job's path as a JSON string without its closing quote (escaping
/// goes byte by byte, and the tails are plain ASCII, so the pieces join).
void append_link(std::string& out, const char* key, const std::string& open_self, const char* tail,
                 bool last = false) {
  append_key(out, key);
  out += open_self;
  out += tail;
  out += '"';
  if (!last) out += ',';
}

}  // namespace

void append_json_string(std::string& out, const std::string& text) {
  for (const char ch : text) {
    const auto byte = static_cast<unsigned char>(ch);
    // Why the fallback: escapes and multi-byte UTF-8 (which nlohmann validates) are rare in
    // ids, names and links; the library writes those strings itself.
    if (byte < 0x20 || byte >= 0x7f || ch == '"' || ch == '\\') {
      out += nlohmann::json(text).dump();
      return;
    }
  }
  out += '"';
  out += text;
  out += '"';
}

std::string compact_json_text(const std::string& text) { return nlohmann::json::parse(text).dump(); }

void append_job_document(std::string& out, const JobSnapshot& job, const std::string* result_text) {
  const JobRecord& r = job.record;
  std::string self;
  append_json_string(self, "/v1/fits/" + r.id);
  self.pop_back();
  // The keys in nlohmann::json's order (byte-wise sorted), optional ones where they sort.
  out += '{';
  append_key(out, "attempts");
  out += std::to_string(r.attempts);
  out += ',';
  append_key(out, "created_at");
  append_json_string(out, r.created_at);
  out += ',';
  if (!r.finished_at.empty()) {
    append_key(out, "duration_seconds");
    append_number(out, r.duration_seconds);
    out += ',';
  }
  if (!r.error.empty()) {
    append_key(out, "error");
    append_json_string(out, r.error);
    out += ',';
  }
  if (!r.finished_at.empty()) {
    append_key(out, "finished_at");
    append_json_string(out, r.finished_at);
    out += ',';
  }
  append_key(out, "id");
  append_json_string(out, r.id);
  out += ',';
  append_key(out, "links");
  out += '{';
  append_link(out, "distribution_plot", self, "/plots/distribution.png");
  append_link(out, "evaluate", self, "/evaluate");
  append_link(out, "preview", self, "/preview.png");
  append_link(out, "preview_exr", self, "/preview.exr");
  append_link(out, "self", self, "");
  append_link(out, "slices_plot", self, "/plots/slices.png");
  append_link(out, "table", self, "/table", true);
  out += "},";
  append_key(out, "options");
  out += '{';
  bool first = true;
  for (const auto& [key, value] : r.options) {  // a std::map: already in byte-wise order
    if (!first) out += ',';
    first = false;
    append_json_string(out, key);
    out += ':';
    append_json_string(out, value);
  }
  out += "},";
  if (job.progress) {
    const JobProgress& p = *job.progress;
    append_key(out, "progress");
    out += '{';
    append_key(out, "fraction");
    append_number(out, p.fraction);
    out += ',';
    append_key(out, "iteration");
    out += std::to_string(p.inner_iteration);
    out += ',';
    append_key(out, "objective");
    append_number(out, p.objective);  // a stage without an objective reports NaN: null
    out += ',';
    append_key(out, "outer_iteration");
    out += std::to_string(p.outer_iteration);
    out += ',';
    append_key(out, "stage");
    append_json_string(out, p.stage);
    out += "},";
  }
  if (result_text) {
    append_key(out, "result");
    out += *result_text;
    out += ',';
  }
  append_key(out, "source");
  out += '{';
  append_key(out, "bytes");
  out += std::to_string(r.upload_bytes);
  out += ',';
  append_key(out, "content_type");
  append_json_string(out, r.content_type);
  out += ',';
  append_key(out, "encoding");
  append_json_string(out, r.encoding);
  out += ',';
  append_key(out, "format");
  append_json_string(out, r.format);
  out += ',';
  append_key(out, "name");
  append_json_string(out, r.source_name);
  out += "},";
  if (!r.started_at.empty()) {
    append_key(out, "started_at");
    append_json_string(out, r.started_at);
    out += ',';
  }
  append_key(out, "status");
  append_json_string(out, to_string(r.status));
  out += '}';
}

}  // namespace brdfmap::service
