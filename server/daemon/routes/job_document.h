// The job resource as JSON text (GET /v1/fits/{id}, the entries of GET /v1/fits, the answers
// of POST /v1/fits and DELETE), written straight into a string: the same bytes as
// nlohmann::json's dump() of the document built as a tree (keys sorted, compact), which
// tests/server/test_job_document.cpp checks against such a tree. Why not the tree: a 100-job
// list page built as one and dumped cost the daemon about 15 million instructions, most of
// them allocating and freeing its nodes; a status read parsed its 6 KB result document into a
// tree only to write it out again.
#pragma once

#include <string>

#include "daemon/jobs/job_queue.h"

namespace brdfmap::service {

/// Appends the job's document to `out`; `result_text`, when given, is the job's result
/// document as compact JSON (compact_json_text) and goes in as "result".
void append_job_document(std::string& out, const JobSnapshot& job, const std::string* result_text);

/// Appends `text` as a JSON string (quotes and escapes as nlohmann::json writes them; throws
/// nlohmann's type_error on invalid UTF-8, as its dump() does).
void append_json_string(std::string& out, const std::string& text);

/// A JSON document's compact text, as nlohmann::json::parse(text).dump() gives it (throws
/// nlohmann's parse_error when it is not JSON).
std::string compact_json_text(const std::string& text);

}  // namespace brdfmap::service
