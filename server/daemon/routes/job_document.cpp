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

/// `"key":value,` for a number, an integer and a string.
void number_field(std::string& out, const char* key, double value) {
  append_key(out, key);
  append_number(out, value);
  out += ',';
}
void integer_field(std::string& out, const char* key, long long value) {
  append_key(out, key);
  out += std::to_string(value);
  out += ',';
}
void string_field(std::string& out, const char* key, const std::string& value) {
  append_key(out, key);
  append_json_string(out, value);
  out += ',';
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
  integer_field(out, "attempts", r.attempts);
  string_field(out, "created_at", r.created_at);
  if (!r.finished_at.empty()) number_field(out, "duration_seconds", r.duration_seconds);
  if (!r.error.empty()) string_field(out, "error", r.error);
  if (!r.finished_at.empty()) string_field(out, "finished_at", r.finished_at);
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
    number_field(out, "fraction", p.fraction);
    integer_field(out, "iteration", p.inner_iteration);
    number_field(out, "objective", p.objective);  // a stage without an objective reports NaN: null
    integer_field(out, "outer_iteration", p.outer_iteration);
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
  integer_field(out, "bytes", static_cast<long long>(r.upload_bytes));
  string_field(out, "content_type", r.content_type);
  string_field(out, "encoding", r.encoding);
  string_field(out, "format", r.format);
  append_key(out, "name");
  append_json_string(out, r.source_name);
  out += "},";
  if (!r.started_at.empty()) string_field(out, "started_at", r.started_at);
  append_key(out, "status");
  append_json_string(out, to_string(r.status));
  out += '}';
}

}  // namespace brdfmap::service
