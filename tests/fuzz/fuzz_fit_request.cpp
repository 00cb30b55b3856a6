// libFuzzer target: the HTTP request-to-fit path of brdfmapd up to the point where a job is
// queued, without running the fit: query parsing (httplib's own parser), the strict query
// checks, upload format and Content-Type rules, fit options (which validate FitOptions and the
// --max-components limit) and the table upload (plus the "no observed sample" rule): the
// handler's own validate_fit_upload (server/daemon/jobs/fit_upload.h).
//
// Input: byte 0 picks the Content-Type; then the query string up to the first '\n'; the rest
// is the body. The documented outcomes are ApiError (a 4xx), FormatError and InvalidArgument
// (400); anything else would be a 500 and is a finding.
#include <httplib.h>

#include <map>
#include <string>

#include "daemon/jobs/fit_backend.h"
#include "daemon/jobs/fit_upload.h"
#include "daemon/http/problem.h"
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
    const FitUpload upload = validate_fit_upload(req, body, 64);
    const FitOptions resolved = resolve_quality_preset(fit_options_from_query(upload.options, 64));
    if (resolved.m_components < 1 || resolved.m_components > 64 || resolved.n_components < 1 ||
        resolved.n_components > 64) {
      std::abort();  // validate_fit_upload let an out-of-range M or N through
    }
    fuzz::check_table(*upload.table);
  } catch (const ApiError& e) {
    if (e.status() < 400 || e.status() >= 500) std::abort();
  } catch (const FormatError&) {
  } catch (const InvalidArgument&) {
  }
  return 0;
}
