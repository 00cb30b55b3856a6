#include "daemon/http/request_framing.h"

#include <algorithm>
#include <cstring>

namespace brdfmap::service {
namespace {

/// No line of a head or a chunk may grow past this (the head limits refuse 8 KiB lines first;
/// this bounds the judge's own buffer whatever those are).
constexpr std::size_t kMaxLine = 65536;
/// A chunk-size line with its extensions.
constexpr std::size_t kMaxChunkLine = 4096;

bool is_tchar(unsigned char c) {
  if (c >= '0' && c <= '9') return true;
  if ((c | 0x20) >= 'a' && (c | 0x20) <= 'z') return true;
  return std::strchr("!#$%&'*+-.^_`|~", c) != nullptr && c != 0;
}

/// A field value byte (RFC 9110 5.5): VCHAR, SP, HTAB, obs-text.
bool is_value_byte(unsigned char c) { return c == '\t' || (c >= 0x20 && c != 0x7f); }

bool is_ows(char c) { return c == ' ' || c == '\t'; }

std::string trim_ows(const std::string& text) {
  std::size_t begin = 0, end = text.size();
  while (begin < end && is_ows(text[begin])) ++begin;
  while (end > begin && is_ows(text[end - 1])) --end;
  return text.substr(begin, end - begin);
}

std::string lower(std::string text) {
  for (char& c : text) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return text;
}

int hex_value(char c) {
  if (c >= '0' && c <= '9') return c - '0';
  if (c >= 'a' && c <= 'f') return c - 'a' + 10;
  if (c >= 'A' && c <= 'F') return c - 'A' + 10;
  return -1;
}

}  // namespace

std::optional<FramingRefusal> RequestFraming::refuse(int status, const char* slug,
                                                     std::string detail) {
  state_ = State::refused;
  return FramingRefusal{status, slug, std::move(detail)};
}

void RequestFraming::begin_message() {
  state_ = State::line_start;
  line_.clear();
  after_cr_ = false;
  remaining_ = 0;
  body_bytes_ = 0;
  body_limit_ = default_body_limit_;
  http10_ = false;
  content_lengths_ = transfer_encodings_ = hosts_ = 0;
  content_length_.clear();
  transfer_encoding_.clear();
  head_ = Head{};
}

bool RequestFraming::limit_body(std::size_t limit) {
  if (message_ != served_) return true;
  body_limit_ = limit;
  return body_bytes_ <= limit;
}

void RequestFraming::next_request() {
  if (!heads_.empty()) heads_.pop_front();
  ++served_;
}

bool RequestFraming::keeps_field(const std::string& lower_name) {
  static const char* const kKept[] = {"authorization", "idempotency-key", "if-none-match",
                                      "content-type",  "content-encoding", "prefer",
                                      "x-request-id"};
  for (const char* name : kKept) {
    if (lower_name == name) return true;
  }
  return false;
}

std::optional<std::string> RequestFraming::raw_field(const std::string& lower_name) const {
  if (heads_.empty()) return std::nullopt;
  for (const auto& [name, value] : heads_.front().fields) {
    if (name == lower_name) return value;
  }
  return std::nullopt;
}

std::optional<FramingRefusal> RequestFraming::feed(const char* data, std::size_t n) {
  std::size_t i = 0;
  while (i < n) {
    if (state_ == State::refused) return FramingRefusal{400, "ambiguous-framing", "refused"};
    if (state_ == State::done) {
      ++message_;
      begin_message();
    }
    if (state_ == State::body_length || state_ == State::chunk_data) {
      // Body bytes are not looked at: skip them in bulk.
      const std::uint64_t take = std::min<std::uint64_t>(remaining_, n - i);
      remaining_ -= take;
      i += static_cast<std::size_t>(take);
      if (remaining_ == 0) {
        state_ = state_ == State::body_length ? State::done : State::chunk_data_end;
      }
      continue;
    }
    if (auto refusal = byte(data[i])) return refusal;
    ++i;
  }
  return std::nullopt;
}

std::optional<FramingRefusal> RequestFraming::byte(char ch) {
  if (after_cr_) {
    after_cr_ = false;
    if (ch != '\n') return refuse(400, "ambiguous-framing", "a CR not followed by LF");
    return end_of_line();
  }
  if (ch == '\r') {
    after_cr_ = true;
    return std::nullopt;
  }
  if (ch == '\n') {
    return refuse(400, "ambiguous-framing", "a line ended by a bare LF (lines end with CRLF)");
  }
  const std::size_t bound = state_ == State::chunk_size ? kMaxChunkLine : kMaxLine;
  if (state_ == State::chunk_data_end || state_ == State::last_chunk_end) {
    return refuse(400, "ambiguous-framing",
                  state_ == State::chunk_data_end
                      ? "chunk data is not followed by CRLF (more data than the chunk size)"
                      : "trailer fields after the last chunk are not accepted");
  }
  if (line_.size() >= bound) {
    return state_ == State::chunk_size
               ? refuse(400, "ambiguous-framing", "a chunk-size line is longer than 4096 bytes")
               : refuse(431, "head-too-large", "a line of the request head is too long");
  }
  line_.push_back(ch);
  return std::nullopt;
}

std::optional<FramingRefusal> RequestFraming::end_of_line() {
  switch (state_) {
    case State::line_start:
      if (line_.empty()) return std::nullopt;  // empty lines before a request (RFC 9112 2.2)
      return request_line();
    case State::field_line:
      if (line_.empty()) return end_of_head();
      return field_line();
    case State::chunk_size:
      return chunk_size_line();
    case State::chunk_data_end:
      state_ = State::chunk_size;
      return std::nullopt;
    case State::last_chunk_end:
      state_ = State::done;
      return std::nullopt;
    default:
      return refuse(400, "ambiguous-framing", "unexpected line end");
  }
}

std::optional<FramingRefusal> RequestFraming::request_line() {
  // METHOD SP request-target SP HTTP-version, single spaces.
  const std::size_t first = line_.find(' ');
  const std::size_t second = first == std::string::npos ? first : line_.find(' ', first + 1);
  const auto bad = [&](const char* what) {
    return refuse(400, "ambiguous-framing",
                  std::string("the request line is not 'METHOD TARGET HTTP/1.1': ") + what);
  };
  if (second == std::string::npos || line_.find(' ', second + 1) != std::string::npos) {
    return bad("it needs exactly two single spaces");
  }
  if (first == 0) return bad("no method");
  for (std::size_t k = 0; k < first; ++k) {
    if (!is_tchar(static_cast<unsigned char>(line_[k]))) return bad("the method is not a token");
  }
  if (second == first + 1) return bad("no target");
  for (std::size_t k = first + 1; k < second; ++k) {
    const auto c = static_cast<unsigned char>(line_[k]);
    if (c <= 0x20 || c == 0x7f) return bad("a control character in the target");
  }
  const std::string version = line_.substr(second + 1);
  if (version != "HTTP/1.1" && version != "HTTP/1.0") return bad("the version is not HTTP/1.1 or HTTP/1.0");
  http10_ = version == "HTTP/1.0";
  line_.clear();
  state_ = State::field_line;
  return std::nullopt;
}

std::optional<FramingRefusal> RequestFraming::field_line() {
  if (is_ows(line_[0])) {
    return refuse(400, "ambiguous-framing", "a header line begins with whitespace (obs-fold)");
  }
  std::size_t colon = 0;
  while (colon < line_.size() && line_[colon] != ':') {
    const auto c = static_cast<unsigned char>(line_[colon]);
    if (is_ows(line_[colon])) {
      return refuse(400, "ambiguous-framing", "whitespace before the colon of a header field");
    }
    if (!is_tchar(c)) return refuse(400, "ambiguous-framing", "a header field name is not a token");
    ++colon;
  }
  if (colon == line_.size()) return refuse(400, "ambiguous-framing", "a header line has no colon");
  if (colon == 0) return refuse(400, "ambiguous-framing", "a header field has an empty name");
  for (std::size_t k = colon + 1; k < line_.size(); ++k) {
    if (!is_value_byte(static_cast<unsigned char>(line_[k]))) {
      return refuse(400, "ambiguous-framing", "a control character in a header field value");
    }
  }
  const std::string name = lower(line_.substr(0, colon));
  const std::string value = trim_ows(line_.substr(colon + 1));
  if (name == "content-length") {
    ++content_lengths_;
    content_length_ = value;
  } else if (name == "transfer-encoding") {
    ++transfer_encodings_;
    transfer_encoding_ = value;
  } else if (name == "host") {
    ++hosts_;
  } else if (keeps_field(name)) {
    const bool seen = std::any_of(head_.fields.begin(), head_.fields.end(),
                                  [&](const auto& field) { return field.first == name; });
    if (seen && name == "authorization") {
      return refuse(400, "ambiguous-framing", "more than one Authorization header");
    }
    if (!seen) head_.fields.emplace_back(name, value);
  }
  line_.clear();
  return std::nullopt;
}

std::optional<FramingRefusal> RequestFraming::end_of_head() {
  if (content_lengths_ > 1) return refuse(400, "ambiguous-framing", "more than one Content-Length header");
  if (transfer_encodings_ > 1) {
    return refuse(400, "ambiguous-framing", "more than one Transfer-Encoding header");
  }
  if (content_lengths_ && transfer_encodings_) {
    return refuse(400, "ambiguous-framing", "both Content-Length and Transfer-Encoding");
  }
  if (hosts_ > 1) return refuse(400, "ambiguous-framing", "more than one Host header");
  // Kept for the handlers (at most a few: a client that pipelines more is closed anyway).
  if (heads_.size() < 8) heads_.push_back(head_);
  if (transfer_encodings_) {
    if (lower(transfer_encoding_) != "chunked") {
      return refuse(400, "ambiguous-framing",
                    "Transfer-Encoding other than 'chunked' (the body's end is unknown)");
    }
    if (http10_) return refuse(400, "ambiguous-framing", "Transfer-Encoding on an HTTP/1.0 request");
    line_.clear();
    state_ = State::chunk_size;
    return std::nullopt;
  }
  if (content_lengths_) {
    const bool digits = !content_length_.empty() && content_length_.size() <= 19 &&
                        content_length_.find_first_not_of("0123456789") == std::string::npos;
    if (!digits) return refuse(400, "ambiguous-framing", "Content-Length is not a number");
    remaining_ = std::stoull(content_length_);
    state_ = remaining_ == 0 ? State::done : State::body_length;
    return std::nullopt;
  }
  state_ = State::done;
  return std::nullopt;
}

std::optional<FramingRefusal> RequestFraming::chunk_size_line() {
  // chunk-size [ BWS ";" chunk-ext ] CRLF; the extensions are not interpreted.
  std::size_t k = 0;
  std::uint64_t size = 0;
  while (k < line_.size() && hex_value(line_[k]) >= 0) {
    if (k == 15) return refuse(400, "ambiguous-framing", "a chunk size has more than 15 hex digits");
    size = size * 16 + static_cast<std::uint64_t>(hex_value(line_[k]));
    ++k;
  }
  if (k == 0) return refuse(400, "ambiguous-framing", "a chunk size is not a hexadecimal number");
  std::size_t rest = k;
  while (rest < line_.size() && is_ows(line_[rest])) ++rest;
  if (rest < line_.size() && line_[rest] != ';') {
    return refuse(400, "ambiguous-framing", "a chunk size is followed by something other than ';'");
  }
  if (rest == line_.size() && rest != k) {
    return refuse(400, "ambiguous-framing", "whitespace after a chunk size");
  }
  for (std::size_t j = rest; j < line_.size(); ++j) {
    if (!is_value_byte(static_cast<unsigned char>(line_[j]))) {
      return refuse(400, "ambiguous-framing", "a control character in a chunk extension");
    }
  }
  line_.clear();
  if (size == 0) {
    state_ = State::last_chunk_end;
    return std::nullopt;
  }
  if (size > body_limit_ || body_bytes_ + size > body_limit_) {
    return refuse(413, "body-too-large",
                  "the chunked body exceeds the limit of " + std::to_string(body_limit_) +
                      " bytes for this request");
  }
  body_bytes_ += size;
  remaining_ = size;
  state_ = State::chunk_data;
  return std::nullopt;
}

}  // namespace brdfmap::service
