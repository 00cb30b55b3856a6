#include "daemon/http/head_limits.h"
#include "daemon/http/thread_slice.h"

#include <poll.h>
#include <sys/socket.h>
#include <sys/syscall.h>
#include <unistd.h>

#include <atomic>
#include <cctype>
#include <cstring>
#include <mutex>

namespace brdfmap::service {

void HeadMeter::start() {
  in_head_ = true;
  request_line_done_ = false;
  line_bytes_ = 0;
  last_was_cr_ = false;
  fields_ = 0;
  total_ = 0;
  read_ahead_ = 0;
}

HeadViolation HeadMeter::feed(const char* data, std::size_t n) {
  if (!in_head_) {
    read_ahead_ += n;
    return HeadViolation::none;
  }
  for (std::size_t i = 0; i < n && in_head_; ++i) {
    ++total_;
    if (data[i] != '\n') {
      ++line_bytes_;
      last_was_cr_ = data[i] == '\r';
    } else {
      // A line ends; "\r\n" and a bare "\n" are both line ends for httplib.
      const std::size_t length = last_was_cr_ ? line_bytes_ - 1 : line_bytes_;
      line_bytes_ = 0;
      last_was_cr_ = false;
      if (!request_line_done_) {
        // Empty lines before the request line are skipped by parsers (RFC 9112 2.2).
        if (length > 0) request_line_done_ = true;
      } else if (length == 0) {
        in_head_ = false;  // the empty line: the head is complete
        read_ahead_ = n - i - 1;
        break;
      } else if (++fields_ > limits_.max_fields) {
        return HeadViolation::too_many_fields;
      }
    }
    if (!request_line_done_ && line_bytes_ > limits_.max_request_line) {
      return HeadViolation::request_line_too_long;
    }
    if (request_line_done_ && line_bytes_ > limits_.max_field_line) return HeadViolation::field_too_long;
    if (total_ > limits_.max_head) return HeadViolation::head_too_large;
  }
  return HeadViolation::none;
}

int head_violation_status(HeadViolation v) {
  return v == HeadViolation::request_line_too_long ? 414 : 431;
}

const char* head_violation_detail(HeadViolation v) {
  switch (v) {
    case HeadViolation::request_line_too_long:
      return "the request line is longer than 8192 bytes";
    case HeadViolation::field_too_long:
      return "a header line is longer than 8192 bytes";
    case HeadViolation::too_many_fields:
      return "the request has more than 100 header lines";
    case HeadViolation::head_too_large:
      return "the request head is larger than 65536 bytes";
    case HeadViolation::none:
      break;
  }
  return "the request head is acceptable";
}

namespace {

struct ThreadState {
  bool metered = false;  ///< a connection thread of the server
  int fd = -1;           ///< the socket the meter's state belongs to
  HeadMeter meter;
  RequestFraming framing;
};

thread_local ThreadState t_state;

std::mutex g_mutex;
std::atomic<bool> g_enabled{false};
HeadLimits g_limits;
std::size_t g_max_body = SIZE_MAX;
RequestRefusalHandler g_handler;

void refuse(int fd, const FramingRefusal& refusal) {
  RequestRefusalHandler handler;
  {
    std::lock_guard<std::mutex> lock(g_mutex);
    handler = g_handler;
  }
  if (handler) handler(fd, refusal);
  // The rest of the request is never read: the connection ends here, and httplib sees its end.
  ::shutdown(fd, SHUT_RDWR);
}

}  // namespace

void set_head_limits(const HeadLimits& limits, std::size_t max_body,
                     RequestRefusalHandler handler) {
  std::lock_guard<std::mutex> lock(g_mutex);
  g_limits = limits;
  g_max_body = max_body;
  g_handler = std::move(handler);
  g_enabled = true;
}

void head_limits_next_request() {
  t_state.meter.start();
  t_state.framing.next_request();
}

bool head_limits_pipelined() {
  return t_state.metered && t_state.fd >= 0 && t_state.framing.pipelined();
}

bool head_limits_limit_body(std::size_t limit) {
  if (t_state.metered && t_state.fd >= 0) return t_state.framing.limit_body(limit);
  return true;
}

std::optional<std::string> head_limits_raw_field(const std::string& lower_name) {
  if (!t_state.metered || t_state.fd < 0) return std::nullopt;
  return t_state.framing.raw_field(lower_name);
}

std::string header_as_sent(const httplib::Request& req, const char* name) {
  std::string lower(name);
  for (char& c : lower) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  if (RequestFraming::keeps_field(lower)) {
    if (auto raw = head_limits_raw_field(lower)) return *raw;
  }
  return req.get_header_value(name);
}

bool head_limits_client_gone() {
  if (!t_state.metered || t_state.fd < 0) return false;
  pollfd p{t_state.fd, POLLRDHUP, 0};
  return ::poll(&p, 1, 0) > 0 && (p.revents & (POLLRDHUP | POLLHUP | POLLERR)) != 0;
}


void MeteredTaskQueue::enqueue(std::function<void()> fn) {
  pool_.enqueue([fn = std::move(fn)] {
    // Once per connection thread (thread_slice.h): a refusal leaves the default slice.
    thread_local const bool sliced = request_time_slice(kConnectionThreadSlice);
    (void)sliced;
    t_state.metered = true;
    t_state.fd = -1;  // each task is one connection
    fn();
    end_bulk_request();  // a connection that ended in a bulk request's answer
  });
}

namespace detail {

/// What recv() does after the system call (see the header).
ssize_t after_recv(int fd, const void* buffer, ssize_t n) {
  ThreadState& s = t_state;
  if (!s.metered || !g_enabled.load(std::memory_order_relaxed)) return n;
  if (s.fd != fd) {
    // The first socket a connection task reads is its client's; any other one is read by a
    // handler (brdfmapd --store postgres: libpq's connection to the database) and is not a
    // request head.
    if (s.fd >= 0) return n;
    s.fd = fd;
    HeadLimits limits;
    std::size_t max_body = SIZE_MAX;
    {
      std::lock_guard<std::mutex> lock(g_mutex);
      limits = g_limits;
      max_body = g_max_body;
    }
    s.meter = HeadMeter(limits);
    s.framing = RequestFraming(max_body);
  }
  if (n <= 0) return n;
  const char* bytes = static_cast<const char*>(buffer);
  const HeadViolation v = s.meter.feed(bytes, static_cast<std::size_t>(n));
  std::optional<FramingRefusal> refusal;
  if (v != HeadViolation::none) {
    refusal = FramingRefusal{head_violation_status(v), "head-too-large", head_violation_detail(v)};
  } else {
    // The framing judge (request_framing.h) reads the same bytes.
    refusal = s.framing.feed(bytes, static_cast<std::size_t>(n));
  }
  if (!refusal) return n;
  refuse(fd, *refusal);
  s.fd = -1;
  return 0;
}

}  // namespace detail
}  // namespace brdfmap::service

// The interposed recv (see head_limits.h): the system call, then the meter.
extern "C" ssize_t recv(int fd, void* buffer, size_t length, int flags) {
  const ssize_t n = static_cast<ssize_t>(
      syscall(SYS_recvfrom, fd, buffer, length, flags, nullptr, nullptr));
  return brdfmap::service::detail::after_recv(fd, buffer, n);
}
