// The validation of a POST /v1/fits request, apart from the handler so that the fuzzer
// (tests/fuzz/fuzz_fit_request.cpp) drives the very code the service runs.
#pragma once

#include <map>
#include <memory>
#include <string>

#include <httplib.h>

#include "daemon/jobs/fit_backend.h"
#include "table/brdf_table.h"

namespace brdfmap::service {

/// A request whose query, headers and options passed their checks (the body not parsed yet).
struct FitRequest {
  UploadFormat format;                       ///< format canonical ("auto" or a format's name)
  std::string content_type;                  ///< the media type of the body
  std::map<std::string, std::string> options;  ///< the fit options given, as text
};

/// A request that passed every check: what the job needs before it is stored.
struct FitUpload : FitRequest {
  std::shared_ptr<const BrdfTable> table;    ///< the parsed body (parsed here, once per job)
};

/// The cheap checks of POST /v1/fits in order: query names, format, name, Content-Type, an
/// empty body, the fit options (against `max_components`). Throws ApiError (4xx) or
/// InvalidArgument (400).
FitRequest check_fit_request(const httplib::Request& req, const std::string& body,
                             int max_components);

/// The costly one: the table itself and the "no observed sample" rule (FormatError or
/// ApiError, 400). The daemon runs it on its upload lane (priority_lane.h).
std::shared_ptr<const BrdfTable> parse_fit_table(const std::string& body,
                                                 const UploadFormat& format);

/// check_fit_request, then parse_fit_table: every check in order.
FitUpload validate_fit_upload(const httplib::Request& req, const std::string& body,
                              int max_components);

}  // namespace brdfmap::service
