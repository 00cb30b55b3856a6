// libFuzzer target: the HTTP request-to-fit path of brdfmapd up to the point where a job is
// queued, without running the fit: query parsing (httplib's own parser), the strict query
// checks, upload format and Content-Type rules, fit options (fit_options_from_query, which
// validates FitOptions and the --max-components limit) and the table upload (parse_upload
// plus the "no observed sample" rule) -- the same calls, in the same order, as
// Service::handle_create_fit (server/daemon/service_routes.cpp).
//
// Input: byte 0 picks the Content-Type; then the query string up to the first '\n'; the rest
// is the body. The documented outcomes are ApiError (a 4xx), FormatError and InvalidArgument
// (400); anything else would be a 500 and is a finding.
#include <httplib.h>

#include <map>
#include <string>

#include "daemon/fit_backend.h"
#include "daemon/http_params.h"
#include "daemon/problem.h"
#include "fuzz_common.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace brdfmap;
  using namespace brdfmap::service;
  if (size < 1) return 0;
  static const char* const types[] = {"text/csv", "application/json", "application/octet-stream",
                                      "text/plain"};
  const std::string input(reinterpret_cast<const char*>(data) + 1, size - 1);
  const std::size_t newline = input.find('\n');
  const std::string query = input.substr(0, newline);
  const std::string body = newline == std::string::npos ? std::string() : input.substr(newline + 1);

  httplib::Request req;
  req.method = "POST";
  req.path = "/v1/fits";
  httplib::detail::parse_query_text(query, req.params);
  req.set_header("Content-Type", types[data[0] % 4]);
  try {
    std::vector<std::string> allowed = {"format", "encoding", "name"};
    for (const auto& n : fit_option_names()) allowed.push_back(n);
    check_query(req, allowed);
    const std::string type = media_type(req);
    UploadFormat format;
    format.format = query_text(req, "format", "auto");
    format.encoding = query_text(req, "encoding", "linear");
    format.source_name = query_text(req, "name", "upload");
    if (format.source_name.empty() || format.source_name.size() > 200) return 0;  // 400
    if (type == "text/csv" || type == "application/json") {
      const std::string implied = type == "text/csv" ? "csv" : "json";
      if (format.format != "auto" && format.format != implied) return 0;  // 400
      format.format = implied;
    } else if (type != "application/octet-stream") {
      return 0;  // 415
    }
    if (body.empty()) return 0;  // 400
    std::map<std::string, std::string> options;
    for (const auto& n : fit_option_names()) {
      if (req.has_param(n.c_str())) options[n] = req.get_param_value(n.c_str());
    }
    const FitOptions fit_options = fit_options_from_query(options, 64);
    const FitOptions resolved = resolve_quality_preset(fit_options);
    if (resolved.m_components < 1 || resolved.m_components > 64 || resolved.n_components < 1 ||
        resolved.n_components > 64) {
      std::abort();  // fit_options_from_query let an out-of-range M or N through
    }
    const BrdfTable table = parse_upload(body, format);
    fuzz::check_table(table);
    (void)table.observed_count();
  } catch (const ApiError& e) {
    if (e.status() < 400 || e.status() >= 500) std::abort();
  } catch (const FormatError&) {
  } catch (const InvalidArgument&) {
  }
  return 0;
}
