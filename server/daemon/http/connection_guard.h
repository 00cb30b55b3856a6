// ConnectionGuard: deadlines per request on top of cpp-httplib 0.11.4, whose timeouts apply
// per read (a client sending one header line every few seconds holds a connection thread
// forever). A watchdog thread looks at the daemon's open connections (the sockets in
// /proc/self/fd whose local port is the service port) every 250 ms and shuts down
// (shutdown(2), so httplib's blocked read returns and its thread is freed) every connection
//  - whose request head has not arrived within `head_deadline` of the connection being seen or
//    the previous response being sent (this also bounds the keep-alive idle time),
//  - whose body has not arrived within `body_deadline` of its head.
// The connection threads report progress from the pre-routing handler, the body reader and
// the access logger (keyed by the peer address and port, as httplib reports them).
// begin_drain() (SIGTERM) shuts down idle connections and partial heads at once and every
// other connection after `drain_grace`. While accepted connections wait for a connection thread
// (their bytes stay unread), heads and keep-alive waits older than `busy_head_deadline` are cut,
// so a queued request (a health probe) gets a thread within about that time.
#pragma once

#include <chrono>
#include <condition_variable>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <utility>

#include <spdlog/spdlog.h>

namespace brdfmap::service {

class ConnectionGuard {
 public:
  using Clock = std::chrono::steady_clock;
  struct Limits {
    Clock::duration head_deadline = std::chrono::seconds(30);
    Clock::duration body_deadline = std::chrono::seconds(120);
    Clock::duration drain_grace = std::chrono::seconds(10);
    /// While connections wait for a thread (their bytes sit unread for 0.5 s), a head still
    /// being read (or an idle keep-alive wait) older than this is cut: the thread reserve.
    Clock::duration busy_head_deadline = std::chrono::seconds(2);
  };

  ConnectionGuard(Limits limits, std::shared_ptr<spdlog::logger> logger);
  ~ConnectionGuard();
  ConnectionGuard(const ConnectionGuard&) = delete;
  ConnectionGuard& operator=(const ConnectionGuard&) = delete;

  /// Starts the watchdog for connections accepted on local port `port`.
  void start(int port);
  void stop();

  /// The head of a request from this peer is in; `expects_body`: a body follows.
  void head_received(const std::string& addr, int port, bool expects_body);
  /// The body is read (the handler runs now; no deadline while it does).
  void body_received(const std::string& addr, int port);
  /// The response is sent; the next head (keep-alive) is awaited.
  void response_sent(const std::string& addr, int port);
  /// SIGTERM: idle connections and partial heads are shut down now, the rest after the grace.
  void begin_drain();

  const Limits& limits() const { return limits_; }
  /// Connections shut down for a missed deadline since the start (for tests and metrics).
  unsigned long long deadline_closes() const;

 private:
  enum class Phase { head, body, handler };
  struct Entry {
    Phase phase = Phase::head;
    Clock::time_point deadline = Clock::time_point::max();
    Clock::time_point updated;
    Clock::time_point head_since;  ///< start of the head phase
    Clock::time_point unread_since = Clock::time_point::max();  ///< bytes unread in the kernel since
    bool closed = false;  ///< shut down by the guard already
  };
  using Key = std::pair<std::string, int>;

  void set_phase(const std::string& addr, int port, Phase phase, Clock::time_point deadline);
  void run();
  void scan();

  Limits limits_;
  std::shared_ptr<spdlog::logger> logger_;
  int port_ = 0;
  mutable std::mutex mutex_;
  std::condition_variable wake_;
  bool stopping_ = false;
  bool draining_ = false;
  Clock::time_point drain_deadline_ = Clock::time_point::max();
  std::map<Key, Entry> entries_;
  unsigned long long deadline_closes_ = 0;
  std::thread thread_;
};

}  // namespace brdfmap::service
