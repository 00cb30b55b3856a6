#include "daemon/http/connection_guard.h"

#include <dirent.h>
#include <netdb.h>
#include <netinet/in.h>
#include <sys/ioctl.h>
#include <sys/socket.h>
#include <sys/stat.h>

#include <cstdlib>
#include <string_view>
#include <vector>

namespace brdfmap::service {
namespace {

/// Numeric host and port of a socket address (as httplib formats remote_addr).
bool numeric_address(const sockaddr_storage& addr, socklen_t length, std::string* host, int* port) {
  char name[NI_MAXHOST];
  if (getnameinfo(reinterpret_cast<const sockaddr*>(&addr), length, name, sizeof name, nullptr, 0,
                  NI_NUMERICHOST) != 0) {
    return false;
  }
  *host = name;
  if (addr.ss_family == AF_INET) {
    *port = ntohs(reinterpret_cast<const sockaddr_in*>(&addr)->sin_port);
  } else if (addr.ss_family == AF_INET6) {
    *port = ntohs(reinterpret_cast<const sockaddr_in6*>(&addr)->sin6_port);
  } else {
    return false;
  }
  return true;
}

struct OpenConnection {
  int fd;
  std::string host;
  int port;
};

/// The connected TCP sockets of this process whose local port is `local_port`.
std::vector<OpenConnection> open_connections(int local_port) {
  std::vector<OpenConnection> out;
  DIR* dir = opendir("/proc/self/fd");
  if (!dir) return out;
  const int dir_fd = dirfd(dir);
  while (dirent* entry = readdir(dir)) {
    char* end = nullptr;
    const long fd = std::strtol(entry->d_name, &end, 10);
    if (end == entry->d_name || *end != '\0' || fd == dir_fd) continue;
    struct stat st {};
    if (fstat(static_cast<int>(fd), &st) != 0 || !S_ISSOCK(st.st_mode)) continue;
    sockaddr_storage local{}, peer{};
    socklen_t local_length = sizeof local, peer_length = sizeof peer;
    if (getsockname(static_cast<int>(fd), reinterpret_cast<sockaddr*>(&local), &local_length) != 0) continue;
    std::string host;
    int port = 0;
    if (!numeric_address(local, local_length, &host, &port) || port != local_port) continue;
    // The listening socket has no peer (ENOTCONN) and is skipped here.
    if (getpeername(static_cast<int>(fd), reinterpret_cast<sockaddr*>(&peer), &peer_length) != 0) continue;
    if (!numeric_address(peer, peer_length, &host, &port)) continue;
    out.push_back({static_cast<int>(fd), host, port});
  }
  closedir(dir);
  return out;
}

/// True when a complete request head waits unread in the socket's receive queue: the
/// connection is queued for a connection thread, not slow, and must not be cut for it.
bool head_waiting(int fd) {
  static thread_local std::vector<char> buffer(64 * 1024);
  const ssize_t n = ::recv(fd, buffer.data(), buffer.size(), MSG_PEEK | MSG_DONTWAIT);
  if (n <= 0) return false;
  const std::string_view text(buffer.data(), static_cast<std::size_t>(n));
  return text.find("\r\n\r\n") != std::string_view::npos;
}

}  // namespace

ConnectionGuard::ConnectionGuard(Limits limits, std::shared_ptr<spdlog::logger> logger)
    : limits_(limits), logger_(std::move(logger)) {}

ConnectionGuard::~ConnectionGuard() { stop(); }

void ConnectionGuard::start(int port) {
  std::lock_guard<std::mutex> lock(mutex_);
  if (thread_.joinable()) return;
  port_ = port;
  stopping_ = false;
  thread_ = std::thread([this] { run(); });
}

void ConnectionGuard::stop() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stopping_ = true;
  }
  wake_.notify_all();
  if (thread_.joinable()) thread_.join();
}

void ConnectionGuard::set_phase(const std::string& addr, int port, Phase phase,
                                Clock::time_point deadline) {
  std::lock_guard<std::mutex> lock(mutex_);
  Entry& e = entries_[{addr, port}];
  e.phase = phase;
  e.deadline = deadline;
  e.updated = Clock::now();
  if (phase == Phase::head) e.head_since = e.updated;
}

void ConnectionGuard::head_received(const std::string& addr, int port, bool expects_body) {
  if (expects_body) {
    set_phase(addr, port, Phase::body, Clock::now() + limits_.body_deadline);
  } else {
    set_phase(addr, port, Phase::handler, Clock::time_point::max());
  }
}

void ConnectionGuard::body_received(const std::string& addr, int port) {
  set_phase(addr, port, Phase::handler, Clock::time_point::max());
}

void ConnectionGuard::response_sent(const std::string& addr, int port) {
  set_phase(addr, port, Phase::head, Clock::now() + limits_.head_deadline);
}

void ConnectionGuard::begin_drain() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    draining_ = true;
    drain_deadline_ = Clock::now() + limits_.drain_grace;
  }
  wake_.notify_all();
}

unsigned long long ConnectionGuard::deadline_closes() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return deadline_closes_;
}

void ConnectionGuard::run() {
  std::unique_lock<std::mutex> lock(mutex_);
  while (!stopping_) {
    lock.unlock();
    scan();
    lock.lock();
    wake_.wait_for(lock, std::chrono::milliseconds(250));
  }
}

void ConnectionGuard::scan() {
  const Clock::time_point started = Clock::now();
  const std::vector<OpenConnection> open = open_connections(port_);
  std::vector<std::pair<int, std::string>> to_close;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    std::map<Key, Entry> seen;
    std::vector<std::pair<const OpenConnection*, Entry*>> held;  // heads being read or idle
    bool waiting = false;  // some connection waits for a thread
    for (const OpenConnection& c : open) {
      const Key key{c.host, c.port};
      auto it = entries_.find(key);
      Entry e;
      if (it == entries_.end()) {
        e.phase = Phase::head;
        e.deadline = started + limits_.head_deadline;
        e.updated = started;
        e.head_since = started;
      } else {
        e = it->second;
      }
      if (e.closed) {
        seen[key] = e;
        continue;
      }
      const Clock::time_point now = Clock::now();
      bool close = now >= e.deadline && !(e.phase == Phase::head && head_waiting(c.fd));
      const char* why = e.phase == Phase::head ? "request head deadline missed"
                                               : "request body deadline missed";
      if (draining_ && (e.phase == Phase::head || now >= drain_deadline_)) {
        close = true;
        why = "shutting down";
      }
      if (close) {
        to_close.emplace_back(c.fd, c.host + ":" + std::to_string(c.port) + " (" + why + ")");
        if (!draining_) ++deadline_closes_;
        e.closed = true;  // not twice while httplib finishes with it
      }
      if (!close && !draining_ && e.phase == Phase::head) {
        int unread = 0;
        if (::ioctl(c.fd, FIONREAD, &unread) == 0 && unread > 0) {
          if (e.unread_since == Clock::time_point::max()) e.unread_since = now;
          if (now - e.unread_since >= std::chrono::milliseconds(500)) waiting = true;
        } else {
          e.unread_since = Clock::time_point::max();
        }
      }
      Entry& stored = seen[key] = e;
      if (!e.closed && e.phase == Phase::head && e.unread_since == Clock::time_point::max()) {
        held.emplace_back(&c, &stored);
      }
    }
    if (waiting) {
      const Clock::time_point now = Clock::now();
      for (auto& [c, e] : held) {
        if (now - e->head_since < limits_.busy_head_deadline) continue;
        to_close.emplace_back(c->fd, c->host + ":" + std::to_string(c->port) +
                                         " (slow request head or idle while connections wait)");
        ++deadline_closes_;
        e->closed = true;
      }
    }
    // Entries reported after the scan began belong to connections opened meanwhile.
    for (const auto& [key, e] : entries_) {
      if (!seen.count(key) && e.updated >= started) seen[key] = e;
    }
    entries_.swap(seen);
  }
  for (const auto& [fd, who] : to_close) {
    ::shutdown(fd, SHUT_RDWR);
    logger_->warn("connection {} closed", who);
  }
}

}  // namespace brdfmap::service
