// Strict query-string and header helpers for the handlers: unknown parameters, repeated
// parameters and malformed numbers are 400 problems that name the parameter.
#pragma once

#include <initializer_list>
#include <string>
#include <vector>

#include <httplib.h>

namespace brdfmap::service {

/// Throws ApiError 400 for a parameter not in `allowed`, or given more than once unless it is
/// in `repeatable`.
void check_query(const httplib::Request& req, const std::vector<std::string>& allowed,
                 const std::vector<std::string>& repeatable = {});

/// The parameter's value, or `fallback` when absent.
std::string query_text(const httplib::Request& req, const std::string& name,
                       const std::string& fallback);

/// A finite number in [lo, hi]; `fallback` when absent. ApiError 400 otherwise.
double query_number(const httplib::Request& req, const std::string& name, double fallback,
                    double lo, double hi);

/// An integer in [lo, hi]; `fallback` when absent. ApiError 400 otherwise.
int query_integer(const httplib::Request& req, const std::string& name, int fallback, int lo,
                  int hi);

/// One of `choices`; `fallback` when absent. ApiError 400 listing the choices otherwise.
std::string query_choice(const httplib::Request& req, const std::string& name,
                         const std::string& fallback, std::initializer_list<const char*> choices);

/// Every value of a repeatable parameter in request order, duplicates kept (httplib 0.11.4
/// drops repeated identical `name=value` pairs from req.params), percent-decoded.
std::vector<std::string> query_values(const httplib::Request& req, const std::string& name);

/// The media type of Content-Type without parameters, lower case ("text/csv").
std::string media_type(const httplib::Request& req);

/// The {id} of a /v1/fits/{id}... path (16 lowercase hex digits); ApiError 404 otherwise.
std::string path_fit_id(const httplib::Request& req);

/// True when `text` is valid UTF-8 (shortest forms, no surrogates, at most U+10FFFF) without
/// control characters (C0, DEL, C1): safe to store, log and echo as JSON.
bool is_clean_utf8(const std::string& text);

/// The token of an `Authorization: Bearer TOKEN` value; the scheme name is case-insensitive
/// (RFC 9110 section 11.1), the token is not. Empty when the value is not of that form.
std::string bearer_token(const std::string& authorization);

/// Fields of `text` separated by `separator` (an empty trailing field is kept).
std::vector<std::string> split(const std::string& text, char separator);

/// Parses a number from text (whole string, finite); false when it is not one.
bool parse_finite(const std::string& text, double* value);

}  // namespace brdfmap::service
