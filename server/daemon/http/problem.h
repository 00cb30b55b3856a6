// The one error envelope of the service: RFC 9457 problem documents, and the exception that
// handlers throw to produce one.
#pragma once

#include <map>
#include <stdexcept>
#include <string>

namespace httplib {
struct Request;
struct Response;
}  // namespace httplib

namespace brdfmap::service {

/// An error answer: HTTP status, a problem type slug ("bad-table" -> type "/problems/bad-table")
/// and a detail message saying what was wrong. Extra headers (Retry-After, Allow,
/// WWW-Authenticate) travel with it.
class ApiError : public std::runtime_error {
 public:
  ApiError(int status, std::string type_slug, const std::string& detail,
           std::map<std::string, std::string> headers = {})
      : std::runtime_error(detail),
        status_(status),
        type_slug_(std::move(type_slug)),
        headers_(std::move(headers)) {}

  int status() const { return status_; }
  const std::string& type_slug() const { return type_slug_; }
  const std::map<std::string, std::string>& headers() const { return headers_; }

 private:
  int status_;
  std::string type_slug_;
  std::map<std::string, std::string> headers_;
};

/// The reason phrase of a status code ("Not Found").
const char* status_title(int status);

/// Replaces the response with a problem document: status, Content-Type
/// application/problem+json, body {type, title, status, detail, instance, request_id}.
void write_problem(const httplib::Request& req, httplib::Response& res, int status,
                   const std::string& type_slug, const std::string& detail);

/// write_problem for an ApiError, with its headers.
void write_problem(const httplib::Request& req, httplib::Response& res, const ApiError& error);

}  // namespace brdfmap::service
