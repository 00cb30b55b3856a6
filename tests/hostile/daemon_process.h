// Test helpers shared by tests/hostile and tests/faults: the real brdfmapd as a child process on
// an ephemeral loopback port with a temporary data directory, and raw-socket HTTP for requests
// a well-behaved client library would never send (malformed, slow, oversized, chunked).
#pragma once

#include <arpa/inet.h>
#include <fcntl.h>
#include <netinet/in.h>
#include <poll.h>
#include <signal.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/types.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <chrono>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <random>
#include <sstream>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

namespace brdfmap::testing {

/// Path of the brdfmapd built next to the tests.
inline std::string brdfmapd_path() { return std::string(BRDFMAP_BINARY_DIR) + "/server/daemon/brdfmapd"; }

/// A fresh, empty directory under the system temp dir (removed by the caller when wanted).
inline std::filesystem::path make_temp_dir(const std::string& prefix) {
  std::string pattern = (std::filesystem::temp_directory_path() / (prefix + "-XXXXXX")).string();
  std::vector<char> buffer(pattern.begin(), pattern.end());
  buffer.push_back('\0');
  if (!mkdtemp(buffer.data())) throw std::runtime_error("mkdtemp failed for " + pattern);
  return std::filesystem::path(buffer.data());
}

/// brdfmapd running as a child process. The constructor waits for the "listening" line the
/// daemon prints on stdout (it names the ephemeral port); stderr (the log) goes to `log_path`.
class DaemonProcess {
 public:
  DaemonProcess(const std::string& data_dir, const std::vector<std::string>& extra_args,
                const std::string& log_path)
      : log_path_(log_path) {
    int out_pipe[2];
    if (pipe(out_pipe) != 0) throw std::runtime_error("pipe failed");
    std::vector<std::string> args = {brdfmapd_path(), "--port", "0", "--data-dir", data_dir};
    args.insert(args.end(), extra_args.begin(), extra_args.end());
    pid_ = fork();
    if (pid_ < 0) throw std::runtime_error("fork failed");
    if (pid_ == 0) {
      dup2(out_pipe[1], STDOUT_FILENO);
      const int log_fd = open(log_path.c_str(), O_WRONLY | O_CREAT | O_APPEND, 0644);
      if (log_fd >= 0) dup2(log_fd, STDERR_FILENO);
      close(out_pipe[0]);
      std::vector<char*> argv;
      for (auto& a : args) argv.push_back(a.data());
      argv.push_back(nullptr);
      execv(argv[0], argv.data());
      _exit(127);
    }
    close(out_pipe[1]);
    out_fd_ = out_pipe[0];
    // Why 60 s: the sanitizer build starts slowly on a loaded 2-core machine.
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(60);
    std::string text;
    while (std::chrono::steady_clock::now() < deadline) {
      pollfd p{out_fd_, POLLIN, 0};
      if (poll(&p, 1, 200) > 0) {
        char chunk[256];
        const ssize_t n = read(out_fd_, chunk, sizeof chunk);
        if (n <= 0) break;
        text.append(chunk, static_cast<std::size_t>(n));
        const auto at = text.find("listening on http://127.0.0.1:");
        if (at != std::string::npos && text.find('\n', at) != std::string::npos) {
          port_ = std::atoi(text.c_str() + at + std::strlen("listening on http://127.0.0.1:"));
          return;
        }
      }
      if (!alive()) break;
    }
    kill_now();
    throw std::runtime_error("brdfmapd did not start; log: " + log_path + "\n" + read_log());
  }
  ~DaemonProcess() { stop(); }
  DaemonProcess(const DaemonProcess&) = delete;
  DaemonProcess& operator=(const DaemonProcess&) = delete;

  int port() const { return port_; }
  pid_t pid() const { return pid_; }

  /// True while the child has not exited.
  bool alive() {
    if (pid_ <= 0) return false;
    int status = 0;
    const pid_t r = waitpid(pid_, &status, WNOHANG);
    if (r == pid_) {
      exit_status_ = status;
      pid_ = -1;
      return false;
    }
    return true;
  }
  /// SIGKILL and reap (the crash the fault tests simulate).
  void kill_now() {
    if (pid_ > 0) {
      kill(pid_, SIGKILL);
      waitpid(pid_, &exit_status_, 0);
      pid_ = -1;
    }
    close_pipe();
  }
  /// SIGTERM, wait up to 20 s for a graceful stop, then SIGKILL. Returns the wait status.
  int stop() {
    if (pid_ > 0) {
      kill(pid_, SIGTERM);
      for (int i = 0; i < 200 && alive(); ++i) std::this_thread::sleep_for(std::chrono::milliseconds(100));
      if (pid_ > 0) kill_now();
    }
    close_pipe();
    return exit_status_;
  }
  std::string read_log() const {
    std::ifstream in(log_path_);
    std::stringstream s;
    s << in.rdbuf();
    return s.str();
  }

 private:
  void close_pipe() {
    if (out_fd_ >= 0) close(out_fd_);
    out_fd_ = -1;
  }
  std::string log_path_;
  pid_t pid_ = -1;
  int out_fd_ = -1;
  int port_ = 0;
  int exit_status_ = 0;
};

/// A raw TCP connection to 127.0.0.1:port (blocking, with a receive timeout).
class RawSocket {
 public:
  explicit RawSocket(int port) {
    fd_ = socket(AF_INET, SOCK_STREAM, 0);
    if (fd_ < 0) throw std::runtime_error("socket failed");
    sockaddr_in addr{};
    addr.sin_family = AF_INET;
    addr.sin_port = htons(static_cast<uint16_t>(port));
    addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    if (connect(fd_, reinterpret_cast<sockaddr*>(&addr), sizeof addr) != 0) {
      close(fd_);
      throw std::runtime_error("connect failed: " + std::string(std::strerror(errno)));
    }
  }
  ~RawSocket() {
    if (fd_ >= 0) close(fd_);
  }
  RawSocket(const RawSocket&) = delete;
  RawSocket& operator=(const RawSocket&) = delete;

  /// Sends everything; false when the peer closed (EPIPE / ECONNRESET).
  bool send_all(const std::string& bytes) {
    std::size_t done = 0;
    while (done < bytes.size()) {
      const ssize_t n = ::send(fd_, bytes.data() + done, bytes.size() - done, MSG_NOSIGNAL);
      if (n <= 0) return false;
      done += static_cast<std::size_t>(n);
    }
    return true;
  }
  /// True when the peer has sent something (or closed) within `ms`.
  bool readable(int ms) {
    pollfd p{fd_, POLLIN, 0};
    return poll(&p, 1, ms) > 0;
  }
  /// Reads until the peer closes, a complete response (headers + Content-Length body) has
  /// arrived, or `timeout_ms` passes.
  std::string receive_response(int timeout_ms = 10000) {
    std::string data;
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::milliseconds(timeout_ms);
    while (std::chrono::steady_clock::now() < deadline) {
      if (!readable(100)) continue;
      char chunk[4096];
      const ssize_t n = ::recv(fd_, chunk, sizeof chunk, 0);
      if (n <= 0) break;
      data.append(chunk, static_cast<std::size_t>(n));
      const auto end = data.find("\r\n\r\n");
      if (end != std::string::npos) {
        const auto cl = data.find("Content-Length: ");
        if (cl != std::string::npos && cl < end) {
          const std::size_t length = std::strtoull(data.c_str() + cl + 16, nullptr, 10);
          if (data.size() >= end + 4 + length) break;
        }
      }
    }
    return data;
  }
  int fd() const { return fd_; }

 private:
  int fd_ = -1;
};

/// A response as parsed from raw bytes.
struct RawResponse {
  int status = 0;  ///< 0 when nothing (or no status line) arrived
  std::map<std::string, std::string> headers;  ///< names lower-cased
  std::string body;
  std::string trailing;  ///< bytes after the first response (a further response), if any
};

inline RawResponse parse_raw_response(const std::string& data) {
  RawResponse r;
  if (data.compare(0, 9, "HTTP/1.1 ") != 0 && data.compare(0, 9, "HTTP/1.0 ") != 0) return r;
  r.status = std::atoi(data.c_str() + 9);
  const auto end = data.find("\r\n\r\n");
  std::istringstream lines(data.substr(0, end));
  std::string line;
  std::getline(lines, line);
  while (std::getline(lines, line)) {
    if (!line.empty() && line.back() == '\r') line.pop_back();
    const auto colon = line.find(':');
    if (colon == std::string::npos) continue;
    std::string name = line.substr(0, colon);
    for (auto& c : name) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    std::string value = line.substr(colon + 1);
    while (!value.empty() && value.front() == ' ') value.erase(value.begin());
    r.headers[name] = value;
  }
  if (end != std::string::npos) {
    r.body = data.substr(end + 4);
    // Anything after Content-Length bytes is a second response on the same connection.
    if (r.headers.count("content-length")) {
      const std::size_t length = std::strtoull(r.headers["content-length"].c_str(), nullptr, 10);
      if (r.body.size() > length) {
        r.trailing = r.body.substr(length);
        r.body.resize(length);
      }
    }
  }
  return r;
}

/// Sends `request` on a fresh connection and parses the answer.
inline RawResponse raw_exchange(int port, const std::string& request, int timeout_ms = 10000) {
  RawSocket s(port);
  s.send_all(request);
  return parse_raw_response(s.receive_response(timeout_ms));
}

/// A small CSV table: a glossy lobe plus diffuse on a coarse grid (enough for a draft fit).
inline std::string small_csv_table(double rho_d = 0.2, double lobe = 4.0, double width_deg = 12.0) {
  std::ostringstream out;
  out << "theta_i,phi_i,theta_o,phi_o,r,g,b\n";
  const double pi = 3.14159265358979323846;
  for (int ti = 0; ti <= 75; ti += 15) {
    for (int pi_ = 0; pi_ < 360; pi_ += 45) {
      for (int to = 0; to <= 75; to += 15) {
        for (int po = 0; po < 360; po += 45) {
          const double a = ti * pi / 180, b = pi_ * pi / 180, c = to * pi / 180, d = po * pi / 180;
          const double hx = std::sin(a) * std::cos(b) + std::sin(c) * std::cos(d);
          const double hy = std::sin(a) * std::sin(b) + std::sin(c) * std::sin(d);
          const double hz = std::cos(a) + std::cos(c);
          const double theta_h = std::atan2(std::sqrt(hx * hx + hy * hy), hz);
          const double w = width_deg * pi / 180;
          const double v = rho_d / pi + lobe * std::exp(-theta_h * theta_h / (2 * w * w));
          out << ti << ',' << pi_ << ',' << to << ',' << po << ',' << v << ',' << v << ',' << v << '\n';
        }
      }
    }
  }
  return out.str();
}

}  // namespace brdfmap::testing
