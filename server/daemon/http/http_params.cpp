#include "daemon/http/http_params.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <optional>
#include <cstdint>
#include <cstdlib>
#include <set>
#include <sstream>

#include "formats/number_text.h"
#include "daemon/http/head_limits.h"
#include "daemon/http/problem.h"

namespace brdfmap::service {
namespace {

std::string join(const std::vector<std::string>& names) {
  std::string out;
  for (const auto& n : names) out += (out.empty() ? "" : ", ") + n;
  return out.empty() ? "none" : out;
}

std::string format_bound(double value) {
  char text[32];
  std::snprintf(text, sizeof text, "%g", value);
  return text;
}

}  // namespace

bool parse_finite(const std::string& text, double* value) {
  const std::optional<double> parsed = parse_real(text);
  if (!parsed) return false;
  *value = *parsed;
  return true;
}

void check_query(const httplib::Request& req, const std::vector<std::string>& allowed,
                 const std::vector<std::string>& repeatable) {
  std::set<std::string> seen;
  for (const auto& [name, value] : req.params) {
    (void)value;
    if (std::find(allowed.begin(), allowed.end(), name) == allowed.end()) {
      throw ApiError(400, "unknown-parameter",
                     "unknown query parameter '" + name.substr(0, 64) + "' (accepted: " +
                         join(allowed) + ")");
    }
    if (!seen.insert(name).second &&
        std::find(repeatable.begin(), repeatable.end(), name) == repeatable.end()) {
      throw ApiError(400, "repeated-parameter", "query parameter '" + name + "' given more than once");
    }
  }
}

std::string query_text(const httplib::Request& req, const std::string& name,
                       const std::string& fallback) {
  return req.has_param(name.c_str()) ? req.get_param_value(name.c_str()) : fallback;
}

double query_number(const httplib::Request& req, const std::string& name, double fallback,
                    double lo, double hi) {
  if (!req.has_param(name.c_str())) return fallback;
  const std::string text = req.get_param_value(name.c_str());
  double value = 0.0;
  if (!parse_finite(text, &value) || value < lo || value > hi) {
    throw ApiError(400, "invalid-parameter",
                   "query parameter '" + name + "': expected a number in [" + format_bound(lo) +
                       ", " + format_bound(hi) + "], got '" + text.substr(0, 64) + "'");
  }
  return value;
}

int query_integer(const httplib::Request& req, const std::string& name, int fallback, int lo,
                  int hi) {
  if (!req.has_param(name.c_str())) return fallback;
  const std::string text = req.get_param_value(name.c_str());
  const std::optional<int> parsed = parse_integer(text);
  const int value = parsed.value_or(0);
  if (!parsed || value < lo || value > hi) {
    throw ApiError(400, "invalid-parameter",
                   "query parameter '" + name + "': expected an integer in [" +
                       std::to_string(lo) + ", " + std::to_string(hi) + "], got '" +
                       text.substr(0, 64) + "'");
  }
  return value;
}

std::string query_choice(const httplib::Request& req, const std::string& name,
                         const std::string& fallback, std::initializer_list<const char*> choices) {
  const std::string value = query_text(req, name, fallback);
  std::vector<std::string> names;
  for (const char* c : choices) {
    if (value == c) return value;
    names.emplace_back(c);
  }
  throw ApiError(400, "invalid-parameter",
                 "query parameter '" + name + "': expected one of " + join(names) + ", got '" +
                     value.substr(0, 64) + "'");
}

namespace {

int hex_value(char ch) {
  if (ch >= '0' && ch <= '9') return ch - '0';
  if (ch >= 'a' && ch <= 'f') return ch - 'a' + 10;
  if (ch >= 'A' && ch <= 'F') return ch - 'A' + 10;
  return -1;
}

std::string percent_decode(const std::string& text) {
  std::string out;
  for (std::size_t i = 0; i < text.size(); ++i) {
    if (text[i] == '+') {
      out.push_back(' ');
    } else if (text[i] == '%' && i + 2 < text.size() && hex_value(text[i + 1]) >= 0 &&
               hex_value(text[i + 2]) >= 0) {
      out.push_back(static_cast<char>(hex_value(text[i + 1]) * 16 + hex_value(text[i + 2])));
      i += 2;
    } else {
      out.push_back(text[i]);
    }
  }
  return out;
}

}  // namespace

std::vector<std::string> query_values(const httplib::Request& req, const std::string& name) {
  std::vector<std::string> values;
  const auto question = req.target.find('?');
  if (question == std::string::npos) return values;
  std::size_t begin = question + 1;
  while (begin <= req.target.size()) {
    std::size_t end = req.target.find('&', begin);
    if (end == std::string::npos) end = req.target.size();
    const std::string pair = req.target.substr(begin, end - begin);
    const auto eq = pair.find('=');
    if (percent_decode(pair.substr(0, eq)) == name) {
      values.push_back(eq == std::string::npos ? std::string() : percent_decode(pair.substr(eq + 1)));
    }
    begin = end + 1;
  }
  return values;
}

std::string media_type(const httplib::Request& req) {
  // As sent: httplib percent-decodes header values ("text%2Fcsv" is not text/csv).
  std::string type = header_as_sent(req, "Content-Type");
  const auto semicolon = type.find(';');
  if (semicolon != std::string::npos) type.resize(semicolon);
  while (!type.empty() && std::isspace(static_cast<unsigned char>(type.back()))) type.pop_back();
  std::transform(type.begin(), type.end(), type.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return type;
}

static bool is_fit_id(const std::string& id) {
  return id.size() == 16 && id.find_first_not_of("0123456789abcdef") == std::string::npos;
}

std::string path_fit_id(const httplib::Request& req) {
  const std::string id = req.matches.size() > 1 ? std::string(req.matches[1]) : std::string();
  if (!is_fit_id(id)) {
    throw ApiError(404, "not-found",
                   "no fit with id '" + id.substr(0, 40) + "' (ids are 16 hex digits)");
  }
  return id;
}

bool is_clean_utf8(const std::string& text) {
  const auto* p = reinterpret_cast<const unsigned char*>(text.data());
  const std::size_t n = text.size();
  for (std::size_t i = 0; i < n;) {
    const unsigned char b = p[i];
    if (b < 0x80) {
      if (b < 0x20 || b == 0x7f) return false;
      ++i;
      continue;
    }
    std::size_t length = 0;
    std::uint32_t code = 0, least = 0;
    if (b >= 0xc2 && b <= 0xdf) {
      length = 2, code = b & 0x1fu, least = 0x80;
    } else if (b >= 0xe0 && b <= 0xef) {
      length = 3, code = b & 0x0fu, least = 0x800;
    } else if (b >= 0xf0 && b <= 0xf4) {
      length = 4, code = b & 0x07u, least = 0x10000;
    } else {
      return false;  // a continuation byte, an overlong lead (c0, c1) or past U+10FFFF
    }
    if (i + length > n) return false;
    for (std::size_t k = 1; k < length; ++k) {
      if ((p[i + k] & 0xc0u) != 0x80u) return false;
      code = (code << 6) | (p[i + k] & 0x3fu);
    }
    if (code < least || code > 0x10ffff || (code >= 0xd800 && code <= 0xdfff)) return false;
    if (code >= 0x80 && code <= 0x9f) return false;  // C1 controls
    i += length;
  }
  return true;
}

std::string bearer_token(const std::string& authorization) {
  static const std::string scheme = "bearer";
  if (authorization.size() <= scheme.size() + 1 || authorization[scheme.size()] != ' ') return {};
  for (std::size_t i = 0; i < scheme.size(); ++i) {
    if (std::tolower(static_cast<unsigned char>(authorization[i])) != scheme[i]) return {};
  }
  return authorization.substr(scheme.size() + 1);
}

std::vector<std::string> split(const std::string& text, char separator) {
  std::vector<std::string> parts;
  std::string part;
  std::istringstream in(text);
  while (std::getline(in, part, separator)) parts.push_back(part);
  if (!text.empty() && text.back() == separator) parts.emplace_back();
  return parts;
}

/// `Prefer: wait=N` (RFC 7240): seconds to wait, 0 when absent; capped at 60.

}  // namespace brdfmap::service
