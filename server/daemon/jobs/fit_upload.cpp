#include "daemon/jobs/fit_upload.h"

#include "daemon/http/http_params.h"
#include "daemon/http/problem.h"
#include "formats/table_format.h"

namespace brdfmap::service {

FitRequest check_fit_request(const httplib::Request& req, const std::string& body,
                             int max_components) {
  std::vector<std::string> allowed = {"format", "encoding", "name"};
  for (const auto& n : fit_option_names()) allowed.push_back(n);
  check_query(req, allowed);

  const std::string type = media_type(req);
  UploadFormat format;
  format.format = query_text(req, "format", "auto");
  format.encoding = query_text(req, "encoding", "linear");
  format.source_name = query_text(req, "name", "upload");
  // Why canonical: an alias (bin, binary, CSV) names the same job as its format's own name.
  if (format.format != "auto") format.format = to_string(parse_table_format(format.format));
  if (format.source_name.empty() || format.source_name.size() > 200) {
    throw ApiError(400, "invalid-parameter", "query parameter 'name': expected 1-200 characters");
  }
  // Why here, before anything is read or stored: the name is written into job.json and echoed
  // in JSON answers and error messages, which must be valid UTF-8 without control characters.
  if (!is_clean_utf8(format.source_name)) {
    throw ApiError(400, "invalid-parameter",
                   "query parameter 'name': expected UTF-8 text without control characters "
                   "(after percent-decoding)");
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
  if (body.empty()) throw ApiError(400, "bad-table", format.source_name + ": the body is empty");

  std::map<std::string, std::string> options;
  for (const auto& n : fit_option_names()) {
    if (req.has_param(n.c_str())) options[n] = req.get_param_value(n.c_str());
  }
  fit_options_from_query(options, max_components);  // 400 on a bad option
  return FitRequest{format, type, options};
}

std::shared_ptr<const BrdfTable> parse_fit_table(const std::string& body,
                                                 const UploadFormat& format) {
  // Parsed once: the job manager hands this table to the worker (and on to previews).
  auto table = std::make_shared<const BrdfTable>(parse_upload(body, format));  // 400 on a bad table
  if (table->observed_count() == 0) {
    throw ApiError(400, "bad-table", format.source_name + ": the table has no observed sample");
  }
  return table;
}

FitUpload validate_fit_upload(const httplib::Request& req, const std::string& body,
                              int max_components) {
  FitUpload upload{check_fit_request(req, body, max_components), nullptr};
  upload.table = parse_fit_table(body, upload.format);
  return upload;
}

}  // namespace brdfmap::service
