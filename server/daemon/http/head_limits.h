// Bounds on a request head, enforced while cpp-httplib 0.11.4 reads it. httplib buffers a
// header line whole before it checks the line's length and accepts any number of header lines,
// so a client could make the daemon hold hundreds of megabytes before authentication (30,000
// lines of 8 KB; a 196 MB request line without a newline). The HeadMeter counts the head's bytes,
// lines and line lengths as they are read and refuses the request as soon as a limit is passed:
// at most one read (4 KiB) beyond the limit is ever buffered.
//
// How it sits in front of httplib's parser without a fork: httplib's shared library reads its
// sockets with recv(), and brdfmapd defines recv() (head_limits.cpp), which the dynamic linker
// binds the library's calls to. The definition forwards to the system call and, on threads
// marked as connection threads (MeteredTaskQueue), feeds what was read to the thread's meter.
// Everywhere else (clients, tests, the fit workers) it is the plain system call.
#pragma once

#include <cstddef>
#include <functional>
#include <memory>
#include <optional>
#include <string>

#include <httplib.h>

#include "daemon/http/request_framing.h"

namespace brdfmap::service {

struct HeadLimits {
  std::size_t max_request_line = 8192;  ///< bytes of the request line (method, target, version)
  std::size_t max_field_line = 8192;    ///< bytes of one header line
  std::size_t max_fields = 100;         ///< header lines
  std::size_t max_head = 65536;         ///< bytes of the whole head
};

enum class HeadViolation { none, request_line_too_long, field_too_long, too_many_fields, head_too_large };

/// The state machine: fed the bytes of a connection as they are read.
class HeadMeter {
 public:
  explicit HeadMeter(HeadLimits limits = {}) : limits_(limits) {}
  /// A new request head begins (a new connection, or a response has been sent).
  void start();
  /// Counts `n` bytes read; after the head's empty line, bytes are not counted until start().
  HeadViolation feed(const char* data, std::size_t n);
  bool in_head() const { return in_head_; }
  /// Bytes read after the head's empty line since it ended (a body, or pipelined requests).
  std::size_t read_ahead() const { return read_ahead_; }

 private:
  HeadLimits limits_;
  bool in_head_ = true;
  bool request_line_done_ = false;
  std::size_t line_bytes_ = 0;  ///< bytes of the current line so far (without '\n')
  bool last_was_cr_ = false;
  std::size_t read_ahead_ = 0;
  std::size_t fields_ = 0;
  std::size_t total_ = 0;
};

/// HTTP status and a one-line reason for a violation (414 for the request line, else 431).
int head_violation_status(HeadViolation v);
const char* head_violation_detail(HeadViolation v);

/// Called on the connection thread when a request is refused while it is read (a head limit,
/// its framing, its body limit), before the connection is closed: `fd` is the socket (the
/// callee may write an answer to it).
using RequestRefusalHandler = std::function<void(int fd, const FramingRefusal& refusal)>;

/// Turns metering on for connection threads of this process: these head limits, the framing
/// judge (request_framing.h) with `max_body` as every request's body limit until
/// head_limits_limit_body lowers it.
void set_head_limits(const HeadLimits& limits, std::size_t max_body, RequestRefusalHandler handler);
/// The calling connection thread has sent a response: the next bytes are a new head.
void head_limits_next_request();
/// On a connection thread: bytes of a request after the one being served have been read
/// (pipelining); httplib 0.11.4 would drop them with its per-request read buffer.
bool head_limits_pipelined();
/// On a connection thread: the served request's body may have at most `limit` bytes; a chunked
/// body past it is refused 413 (and the connection closed) as its chunk sizes arrive. Returns
/// false when the chunk sizes already read (with the head) add up past it: the caller refuses.
bool head_limits_limit_body(std::size_t limit);
/// On a connection thread: the served request's value of the field `lower_name` as the client
/// sent it (httplib percent-decodes header values; RequestFraming::keeps_field names the fields
/// kept); nullopt elsewhere or when there was none.
std::optional<std::string> head_limits_raw_field(const std::string& lower_name);
/// The value of header `name` as sent: the judge's raw value on a connection thread, else
/// httplib's (decoded) one; "" when the request has none. Every header value the service
/// compares or interprets is read through this.
std::string header_as_sent(const httplib::Request& req, const char* name);
/// On a connection thread: the client has closed or reset its connection (nothing sent now
/// could arrive); false elsewhere.
bool head_limits_client_gone();

/// httplib's thread pool, with every task's thread marked as a connection thread (metered).
class MeteredTaskQueue : public httplib::TaskQueue {
 public:
  explicit MeteredTaskQueue(std::size_t threads) : pool_(threads) {}
  void enqueue(std::function<void()> fn) override;
  void shutdown() override { pool_.shutdown(); }

 private:
  httplib::ThreadPool pool_;
};

}  // namespace brdfmap::service
