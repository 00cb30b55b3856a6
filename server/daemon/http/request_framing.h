// RequestFraming: the one judge of HTTP/1.1 message framing (RFC 9112), fed every byte a
// connection thread reads, before httplib parses it, before any handler and before
// authentication. cpp-httplib 0.11.4 is lenient where leniency lets a request hide inside
// another: it takes "Content-Length : 44" as no header, a chunk whose data is not followed by
// CRLF as the end of the body, a bad chunk size as a 400 on a connection it keeps open, a bare
// LF as a line end. A proxy in front may read such bytes differently (request smuggling). The
// judge reads the same bytes as a strict state machine and refuses, with 400 and the
// connection closed, anything whose end is not unambiguous:
//  - lines not ended by CRLF (a bare LF or a bare CR), a control character in a field value,
//  - obs-fold (a line beginning with SP or HTAB), whitespace before a field's colon, a field
//    line without a colon or with an empty or non-token name,
//  - a request line that is not METHOD SP TARGET SP HTTP/1.0|1.1,
//  - more than one Content-Length, Transfer-Encoding, Host or Authorization, Content-Length
//    with Transfer-Encoding, a Content-Length that is not digits, a Transfer-Encoding other
//    than "chunked" (or on HTTP/1.0),
//  - a chunk size that is not hex (or longer than 15 digits), a chunk line longer than 4 KiB,
//    chunk data not followed by CRLF, trailer fields after the last chunk.
// It also bounds a chunked body while it is read: when the chunk sizes add up past the body
// limit of the request, 413 before the chunk's data arrives.
//
// Requests follow each other: once a message's framing ends, the next byte starts the next
// message. The judge keeps the raw values, as sent, of each head's fields that the service reads
// (Authorization, Idempotency-Key, If-None-Match, Content-Type, Content-Encoding, Prefer,
// X-Request-ID): httplib percent-decodes header values, so "ab%41cd" would match "abAcd",
// "%22" in an entity tag a quote and "text%2Fcsv" the media type text/csv.
#pragma once

#include <cstddef>
#include <cstdint>
#include <deque>
#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace brdfmap::service {

/// Why a request is refused while it is read.
struct FramingRefusal {
  int status = 400;  ///< 400 (framing), 413 (body limit), 431 (a line past the judge's bound)
  std::string slug;  ///< problem type: ambiguous-framing, body-too-large, head-too-large
  std::string detail;
};

class RequestFraming {
 public:
  explicit RequestFraming(std::size_t body_limit = SIZE_MAX)
      : default_body_limit_(body_limit), body_limit_(body_limit) {}

  /// Judges `n` more bytes of the connection. Returns the refusal as soon as one is found (the
  /// judge then stays refused: the connection must end).
  std::optional<FramingRefusal> feed(const char* data, std::size_t n);

  /// The served request's body may have at most `limit` bytes (chunked bodies are checked as
  /// they arrive). Ignored when the judge is already past that request (pipelining). Returns
  /// false when the chunk sizes read so far already add up past `limit`: a chunk-size line that
  /// arrived in the same read as the head was judged against the default limit, before the
  /// route's was known (the caller refuses the request).
  bool limit_body(std::size_t limit);
  /// The served request has been answered: the next one is served.
  void next_request();
  /// Bytes of a request after the served one have been read (pipelining).
  bool pipelined() const { return message_ > served_; }
  /// The served request's value of the field `lower_name` (lower case; one of the fields kept,
  /// see the file comment) as sent, leading and trailing OWS removed, the first one when it
  /// repeats (as httplib's get_header_value); nullopt when it had none or its head is not
  /// complete.
  std::optional<std::string> raw_field(const std::string& lower_name) const;
  std::optional<std::string> raw_authorization() const { return raw_field("authorization"); }
  std::optional<std::string> raw_idempotency_key() const { return raw_field("idempotency-key"); }
  /// Whether the judge keeps the raw value of the field `lower_name`.
  static bool keeps_field(const std::string& lower_name);

 private:
  enum class State {
    line_start,    ///< in the request line (empty lines before it are skipped)
    field_line,    ///< in a header field line (or the empty line that ends the head)
    body_length,   ///< in a Content-Length body
    chunk_size,    ///< in a chunk-size line
    chunk_data,    ///< in a chunk's data
    chunk_data_end,    ///< the CRLF after a chunk's data
    last_chunk_end,    ///< the CRLF after the last chunk (no trailer fields)
    done,          ///< the message ended; the next byte starts another
    refused,
  };
  struct Head {
    /// (lower-case name, raw value) of the kept fields, first occurrence of each.
    std::vector<std::pair<std::string, std::string>> fields;
  };

  std::optional<FramingRefusal> byte(char ch);
  std::optional<FramingRefusal> end_of_line();
  std::optional<FramingRefusal> request_line();
  std::optional<FramingRefusal> field_line();
  std::optional<FramingRefusal> end_of_head();
  std::optional<FramingRefusal> chunk_size_line();
  std::optional<FramingRefusal> refuse(int status, const char* slug, std::string detail);
  void begin_message();

  std::size_t default_body_limit_;
  State state_ = State::line_start;
  std::string line_;      ///< the current line without its CRLF
  bool after_cr_ = false;  ///< the previous byte was CR
  std::uint64_t remaining_ = 0;  ///< bytes left of a Content-Length body or a chunk
  std::uint64_t body_bytes_ = 0;  ///< chunk sizes so far
  std::size_t body_limit_;
  bool http10_ = false;
  int content_lengths_ = 0, transfer_encodings_ = 0, hosts_ = 0;
  std::string content_length_, transfer_encoding_;
  Head head_;                 ///< the head being read
  std::deque<Head> heads_;    ///< complete heads not yet answered, the served one first
  std::size_t message_ = 0;   ///< index of the message being read
  std::size_t served_ = 0;    ///< index of the message being served
};

}  // namespace brdfmap::service
