#include "daemon/http/problem.h"

#include <httplib.h>

#include <nlohmann/json.hpp>

namespace brdfmap::service {

const char* status_title(int status) {
  switch (status) {
    case 400: return "Bad Request";
    case 401: return "Unauthorized";
    case 403: return "Forbidden";
    case 404: return "Not Found";
    case 405: return "Method Not Allowed";
    case 408: return "Request Timeout";
    case 409: return "Conflict";
    case 411: return "Length Required";
    case 413: return "Content Too Large";
    case 414: return "URI Too Long";
    case 415: return "Unsupported Media Type";
    case 416: return "Range Not Satisfiable";
    case 422: return "Unprocessable Content";
    case 431: return "Request Header Fields Too Large";
    case 500: return "Internal Server Error";
    case 501: return "Not Implemented";
    case 503: return "Service Unavailable";
    default: return status >= 500 ? "Server Error" : "Client Error";
  }
}

void write_problem(const httplib::Request& req, httplib::Response& res, int status,
                   const std::string& type_slug, const std::string& detail) {
  nlohmann::json doc = {
      {"type", type_slug.empty() ? std::string("about:blank") : "/problems/" + type_slug},
      {"title", status_title(status)},
      {"status", status},
      {"detail", detail},
      {"instance", req.path},
  };
  const std::string request_id = res.get_header_value("X-Request-ID");
  if (!request_id.empty()) doc["request_id"] = request_id;
  res.status = status;
  // Why: replace=error_handler_t::replace keeps a detail that quotes invalid UTF-8 from an
  // upload serialisable instead of throwing inside the error path.
  res.set_content(doc.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace),
                  "application/problem+json");
}

void write_problem(const httplib::Request& req, httplib::Response& res, const ApiError& error) {
  for (const auto& [name, value] : error.headers()) res.set_header(name, value);
  write_problem(req, res, error.status(), error.type_slug(), error.what());
}

}  // namespace brdfmap::service
