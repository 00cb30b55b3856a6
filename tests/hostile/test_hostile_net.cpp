// Network-level defects of issue 11 against the real brdfmapd: a second daemon on a port or a
// data directory in use (item 6), keep-alive latency (item 7), ambiguous framing answered and
// closed (item 1), per-request deadlines and the exit bound after SIGTERM (item 3).
#include <algorithm>
#include <atomic>
#include <catch2/catch.hpp>
#include <httplib.h>
#include <nlohmann/json.hpp>

#include "hostile/daemon_process.h"

namespace {

using brdfmap::testing::brdfmapd_path;
using brdfmap::testing::DaemonProcess;
using brdfmap::testing::make_temp_dir;
using brdfmap::testing::parse_raw_response;
using brdfmap::testing::RawResponse;
using brdfmap::testing::RawSocket;
using Clock = std::chrono::steady_clock;

struct TempDir {
  std::filesystem::path path = make_temp_dir("brdfmap-net");
  ~TempDir() {
    std::error_code ec;
    std::filesystem::remove_all(path, ec);
  }
};

/// Runs brdfmapd with `args` until it exits or `timeout` passes (then SIGKILL). Returns the
/// exit code (-1 when it had to be killed); stdout and stderr are captured.
int run_daemon(const std::vector<std::string>& args, const std::filesystem::path& dir,
               std::chrono::seconds timeout, std::string* out, std::string* err) {
  const std::string out_path = (dir / "second.out").string();
  const std::string err_path = (dir / "second.err").string();
  const pid_t pid = fork();
  REQUIRE(pid >= 0);
  if (pid == 0) {
    const int o = open(out_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    const int e = open(err_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    dup2(o, STDOUT_FILENO);
    dup2(e, STDERR_FILENO);
    std::vector<std::string> all = {brdfmapd_path()};
    all.insert(all.end(), args.begin(), args.end());
    std::vector<char*> argv;
    for (auto& a : all) argv.push_back(a.data());
    argv.push_back(nullptr);
    execv(argv[0], argv.data());
    _exit(127);
  }
  int status = 0;
  int code = -1;
  const auto deadline = Clock::now() + timeout;
  for (;;) {
    const pid_t r = waitpid(pid, &status, WNOHANG);
    if (r == pid) {
      code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
      break;
    }
    if (Clock::now() > deadline) {
      kill(pid, SIGKILL);
      waitpid(pid, &status, 0);
      break;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  auto slurp = [](const std::string& p) {
    std::ifstream in(p);
    std::stringstream s;
    s << in.rdbuf();
    return s.str();
  };
  *out = slurp(out_path);
  *err = slurp(err_path);
  return code;
}

/// Reads everything until the peer closes or `timeout_ms` passes; `*closed` says which.
std::string read_until_close(RawSocket& s, int timeout_ms, bool* closed) {
  std::string data;
  *closed = false;
  const auto deadline = Clock::now() + std::chrono::milliseconds(timeout_ms);
  while (Clock::now() < deadline) {
    if (!s.readable(50)) continue;
    char chunk[4096];
    const ssize_t n = ::recv(s.fd(), chunk, sizeof chunk, 0);
    if (n <= 0) {
      *closed = true;
      break;
    }
    data.append(chunk, static_cast<std::size_t>(n));
  }
  return data;
}

std::size_t count_of(const std::string& text, const std::string& needle) {
  std::size_t n = 0;
  for (auto at = text.find(needle); at != std::string::npos; at = text.find(needle, at + 1)) ++n;
  return n;
}

}  // namespace

TEST_CASE("net: a second daemon on a port in use exits 1 naming the port", "[hostile][net]") {
  TempDir tmp;
  DaemonProcess first((tmp.path / "a").string(), {"--workers", "0"}, (tmp.path / "a.log").string());
  std::string out, err;
  const int code = run_daemon({"--port", std::to_string(first.port()), "--data-dir",
                               (tmp.path / "b").string(), "--workers", "0"},
                              tmp.path, std::chrono::seconds(15), &out, &err);
  INFO("stdout: " << out << "\nstderr: " << err);
  REQUIRE(out.find("listening on") == std::string::npos);
  REQUIRE(code == 1);
  REQUIRE(err.find("port " + std::to_string(first.port())) != std::string::npos);
  REQUIRE(err.find("in use") != std::string::npos);
  REQUIRE(first.alive());
}

TEST_CASE("net: a second daemon on a data directory in use exits 1 naming it and the holder",
          "[hostile][net]") {
  TempDir tmp;
  const std::string data = (tmp.path / "data").string();
  DaemonProcess first(data, {"--workers", "0"}, (tmp.path / "a.log").string());
  std::string out, err;
  const int code = run_daemon({"--port", "0", "--data-dir", data, "--workers", "0"}, tmp.path,
                              std::chrono::seconds(15), &out, &err);
  INFO("stdout: " << out << "\nstderr: " << err);
  REQUIRE(out.find("listening on") == std::string::npos);
  REQUIRE(code == 1);
  REQUIRE(err.find(data) != std::string::npos);
  REQUIRE(err.find("pid " + std::to_string(first.pid())) != std::string::npos);
  // Once the first stops, the directory is free again.
  first.stop();
  DaemonProcess again(data, {"--workers", "0"}, (tmp.path / "c.log").string());
  REQUIRE(again.alive());
}

TEST_CASE("net: 50 keep-alive requests on one connection take well under the delayed-ACK cost",
          "[hostile][net]") {
  TempDir tmp;
  DaemonProcess d((tmp.path / "data").string(), {"--workers", "0"}, (tmp.path / "d.log").string());
  RawSocket s(d.port());
  const std::string request = "GET /livez HTTP/1.1\r\nHost: 127.0.0.1\r\n\r\n";
  // A first exchange outside the measurement (connection set-up, first-request costs).
  REQUIRE(s.send_all(request));
  REQUIRE(parse_raw_response(s.receive_response(5000)).status == 200);
  const auto start = Clock::now();
  for (int i = 0; i < 50; ++i) {
    REQUIRE(s.send_all(request));
    const RawResponse r = parse_raw_response(s.receive_response(5000));
    REQUIRE(r.status == 200);
  }
  const double seconds = std::chrono::duration<double>(Clock::now() - start).count();
  WARN("50 keep-alive GET /livez: " << seconds * 1000 << " ms");
  // With Nagle and delayed ACK each took ~40 ms (2 s in all).
  REQUIRE(seconds < 0.5);
}

TEST_CASE("net: ambiguous framing is answered 400 once and the connection closed",
          "[hostile][net]") {
  TempDir tmp;
  DaemonProcess d((tmp.path / "data").string(), {"--workers", "0", "--request-timeout", "5"},
                  (tmp.path / "d.log").string());
  const std::string smuggled = "GET /metrics HTTP/1.1\r\nHost: 127.0.0.1\r\n\r\n";
  const std::string cl = "Content-Length: " + std::to_string(smuggled.size()) + "\r\n";
  const std::string post = "POST /v1/fits HTTP/1.1\r\nHost: 127.0.0.1\r\nContent-Type: text/csv\r\n";
  struct Case {
    const char* name;
    std::string request;
  };
  const std::vector<Case> cases = {
      {"body on GET", "GET /livez HTTP/1.1\r\nHost: 127.0.0.1\r\n" + cl + "\r\n" + smuggled},
      {"body on HEAD", "HEAD /livez HTTP/1.1\r\nHost: 127.0.0.1\r\n" + cl + "\r\n" + smuggled},
      {"body on OPTIONS", "OPTIONS /livez HTTP/1.1\r\nHost: 127.0.0.1\r\n" + cl + "\r\n" + smuggled},
      {"Content-Length and Transfer-Encoding",
       post + cl + "Transfer-Encoding: chunked\r\n\r\n0\r\n\r\n" + smuggled},
      {"duplicate Content-Length", post + cl + cl + "\r\n" + smuggled + smuggled},
      {"malformed chunk size", post + "Transfer-Encoding: chunked\r\n\r\nzz\r\n" + smuggled},
  };
  for (const auto& c : cases) {
    INFO("case: " << c.name);
    RawSocket s(d.port());
    REQUIRE(s.send_all(c.request));
    bool closed = false;
    const std::string data = read_until_close(s, 8000, &closed);
    INFO("answer: " << data.substr(0, 400));
    REQUIRE(count_of(data, "HTTP/1.1 ") == 1);  // no second (smuggled) answer
    REQUIRE(data.find("brdfmap_") == std::string::npos);  // the metrics never ran
    REQUIRE(parse_raw_response(data).status == 400);
    REQUIRE(closed);
  }
  httplib::Client client("127.0.0.1", d.port());
  REQUIRE(client.Get("/livez")->status == 200);
}

TEST_CASE("net: slow request heads are cut at the head deadline and /livez answers",
          "[hostile][net]") {
  TempDir tmp;
  // 4 connection threads, all taken by clients that send a header line every 0.5 s: the
  // per-read timeout (2 s) never fires, only the deadline of the whole head does.
  DaemonProcess d((tmp.path / "data").string(),
                  {"--workers", "0", "--request-timeout", "2", "--http-threads", "4"},
                  (tmp.path / "d.log").string());
  std::atomic<bool> stop{false};
  std::atomic<int> cut{0};
  std::vector<std::thread> slow;
  for (int k = 0; k < 6; ++k) {
    slow.emplace_back([&] {
      RawSocket s(d.port());
      if (!s.send_all("GET /livez HTTP/1.1\r\nHost: 127.0.0.1\r\n")) return;
      const auto end = Clock::now() + std::chrono::seconds(15);
      while (!stop && Clock::now() < end) {
        if (s.readable(500)) {  // the server closed (or answered) the slow head
          ++cut;
          return;
        }
        if (!s.send_all("X-Slow: 1\r\n")) {
          ++cut;
          return;
        }
      }
    });
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(700));
  httplib::Client client("127.0.0.1", d.port());
  client.set_connection_timeout(10);
  client.set_read_timeout(10);
  const auto start = Clock::now();
  const auto res = client.Get("/livez");
  const double seconds = std::chrono::duration<double>(Clock::now() - start).count();
  stop = true;
  for (auto& t : slow) t.join();
  WARN("/livez with 6 slow heads on 4 threads answered after " << seconds << " s");
  REQUIRE(res);
  REQUIRE(res->status == 200);
  REQUIRE(seconds < 6.0);
  REQUIRE(cut == 6);
}

TEST_CASE("net: SIGTERM ends the process within the bound even with slow connections open",
          "[hostile][net]") {
  TempDir tmp;
  // Default timeouts (30 s per read): slow clients alone would hold it for as long as they like.
  DaemonProcess d((tmp.path / "data").string(), {"--workers", "0"}, (tmp.path / "d.log").string());
  std::atomic<bool> stop{false};
  std::vector<std::thread> slow;
  for (int k = 0; k < 4; ++k) {
    slow.emplace_back([&, k] {
      RawSocket s(d.port());
      // Two slow heads, two slow bodies (a body of 10,000 bytes sent a byte every 0.5 s).
      const std::string head = k % 2 ? "POST /v1/fits HTTP/1.1\r\nHost: 127.0.0.1\r\nContent-Type: text/csv\r\nContent-Length: 10000\r\n\r\n"
                                     : "GET /livez HTTP/1.1\r\nHost: 127.0.0.1\r\n";
      if (!s.send_all(head)) return;
      const auto end = Clock::now() + std::chrono::seconds(40);
      while (!stop && Clock::now() < end) {
        if (s.readable(500)) return;
        if (!s.send_all(k % 2 ? "x" : "X-Slow: 1\r\n")) return;
      }
    });
  }
  std::this_thread::sleep_for(std::chrono::seconds(1));
  const auto start = Clock::now();
  REQUIRE(kill(d.pid(), SIGTERM) == 0);
  while (d.alive() && Clock::now() - start < std::chrono::seconds(30)) {
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  const double seconds = std::chrono::duration<double>(Clock::now() - start).count();
  const bool exited = !d.alive();
  stop = true;
  for (auto& t : slow) t.join();
  WARN("exit " << seconds << " s after SIGTERM with 4 slow connections");
  REQUIRE(exited);
  // The documented bound: --drain-grace (10 s) + 5 s.
  REQUIRE(seconds < 15.0);
}

TEST_CASE("net: with every connection thread held by slow heads, a queued /livez gets a thread",
          "[hostile][net]") {
  TempDir tmp;
  // The default 30 s timeouts: only the reserve rule (cut heads older than 2 s while
  // connections wait for a thread) frees a thread in time.
  DaemonProcess d((tmp.path / "data").string(), {"--workers", "0", "--http-threads", "4"},
                  (tmp.path / "d.log").string());
  std::atomic<bool> stop{false};
  std::vector<std::thread> slow;
  for (int k = 0; k < 6; ++k) {
    slow.emplace_back([&] {
      RawSocket s(d.port());
      if (!s.send_all("GET /livez HTTP/1.1\r\nHost: 127.0.0.1\r\n")) return;
      const auto end = Clock::now() + std::chrono::seconds(20);
      while (!stop && Clock::now() < end) {
        if (s.readable(500)) return;
        if (!s.send_all("X-Slow: 1\r\n")) return;
      }
    });
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(700));
  httplib::Client client("127.0.0.1", d.port());
  client.set_connection_timeout(15);
  client.set_read_timeout(15);
  const auto start = Clock::now();
  const auto res = client.Get("/livez");
  const double seconds = std::chrono::duration<double>(Clock::now() - start).count();
  stop = true;
  for (auto& t : slow) t.join();
  WARN("/livez with 6 slow heads on 4 threads (30 s timeouts) answered after " << seconds << " s");
  REQUIRE(res);
  REQUIRE(res->status == 200);
  REQUIRE(seconds < 5.0);
}

/// Reads until `needle` has arrived, the peer closes or `timeout_ms` passes.
std::string read_until(RawSocket& s, const std::string& needle, int timeout_ms) {
  std::string data;
  const auto deadline = Clock::now() + std::chrono::milliseconds(timeout_ms);
  while (Clock::now() < deadline && data.find(needle) == std::string::npos) {
    if (!s.readable(50)) continue;
    char chunk[4096];
    const ssize_t n = ::recv(s.fd(), chunk, sizeof chunk, 0);
    if (n <= 0) break;
    data.append(chunk, static_cast<std::size_t>(n));
  }
  return data;
}

TEST_CASE("net: Expect 100-continue is refused 401 / 413 before the body is invited",
          "[hostile][net]") {
  TempDir tmp;
  const auto token_file = tmp.path / "token";
  { std::ofstream(token_file) << "s3cret-token-value-0123456789abcdef\n"; }
  DaemonProcess d((tmp.path / "data").string(),
                  {"--workers", "0", "--token-file", token_file.string(), "--max-upload-bytes",
                   "100000"},
                  (tmp.path / "d.log").string());
  auto head = [](const std::string& auth, std::size_t length) {
    return "POST /v1/fits HTTP/1.1\r\nHost: 127.0.0.1\r\nContent-Type: text/csv\r\n" + auth +
           "Content-Length: " + std::to_string(length) + "\r\nExpect: 100-continue\r\n\r\n";
  };
  struct Case {
    const char* name;
    std::string request;
    int status;
  };
  const std::string good = "Authorization: Bearer s3cret-token-value-0123456789abcdef\r\n";
  const std::vector<Case> refused = {
      {"no token", head("", 5000), 401},
      {"wrong token", head("Authorization: Bearer wrong\r\n", 5000), 401},
      {"body above --max-upload-bytes", head(good, 200000), 413},
  };
  for (const auto& c : refused) {
    INFO("case: " << c.name);
    RawSocket s(d.port());
    REQUIRE(s.send_all(c.request));
    bool closed = false;
    const std::string data = read_until_close(s, 5000, &closed);
    INFO("answer: " << data.substr(0, 300));
    REQUIRE(data.find("100 Continue") == std::string::npos);
    const RawResponse r = parse_raw_response(data);
    REQUIRE(r.status == c.status);
    REQUIRE(r.headers.count("x-request-id") == 1);
    REQUIRE(r.headers.at("content-type").find("application/problem+json") != std::string::npos);
  }
  // The check can pass: an authorised, small upload is invited to send its body.
  RawSocket s(d.port());
  REQUIRE(s.send_all(head(good, 10)));
  const std::string invited = read_until(s, "\r\n\r\n", 5000);
  REQUIRE(invited.rfind("HTTP/1.1 100 Continue", 0) == 0);
}

TEST_CASE("net: answers to requests httplib cannot parse carry a request id", "[hostile][net]") {
  TempDir tmp;
  DaemonProcess d((tmp.path / "data").string(), {"--workers", "0"}, (tmp.path / "d.log").string());
  const std::vector<std::pair<const char*, std::string>> cases = {
      {"URI above 8 KiB", "GET /livez?x=" + std::string(9000, 'a') + " HTTP/1.1\r\nHost: h\r\n\r\n"},
      {"malformed request line", "NONSENSE\r\nHost: h\r\n\r\n"},
  };
  for (const auto& [name, request] : cases) {
    INFO("case: " << name);
    RawSocket s(d.port());
    REQUIRE(s.send_all(request));
    bool closed = false;
    const std::string data = read_until_close(s, 5000, &closed);
    INFO("answer: " << data.substr(0, 300));
    const RawResponse r = parse_raw_response(data);
    REQUIRE(r.status >= 400);
    REQUIRE(r.status < 500);
    REQUIRE(r.headers.count("x-request-id") == 1);
    REQUIRE(!r.headers.at("x-request-id").empty());
  }
}

/// VmRSS of a process in KiB (0 when unreadable).
long rss_kib(pid_t pid) {
  std::ifstream in("/proc/" + std::to_string(pid) + "/status");
  std::string line;
  while (std::getline(in, line)) {
    if (line.rfind("VmRSS:", 0) == 0) return std::stol(line.substr(6));
  }
  return 0;
}

TEST_CASE("net: oversized request heads are refused before they are buffered, also with a token",
          "[hostile][net]") {
  TempDir tmp;
  const auto token_file = tmp.path / "token";
  { std::ofstream(token_file) << "s3cret-token-value-0123456789abcdef\n"; }
  DaemonProcess d((tmp.path / "data").string(), {"--workers", "0", "--token-file", token_file.string()},
                  (tmp.path / "d.log").string());
  struct Case {
    const char* name;
    std::string start;
    std::string repeated;  // sent over and over until the daemon stops reading
    int status;
  };
  const std::vector<Case> cases = {
      {"30,000 header lines of 8 KB", "GET /v1/fits HTTP/1.1\r\nHost: h\r\n",
       "X-Filler: " + std::string(8000, 'a') + "\r\n", 431},
      {"a 200 MB request line without a newline", "GET /", std::string(1 << 20, 'a'), 414},
      {"a 100 MB header line", "GET /v1/fits HTTP/1.1\r\nX-Long: ", std::string(1 << 20, 'b'), 431},
  };
  const long before = rss_kib(d.pid());
  REQUIRE(before > 0);
  for (const auto& c : cases) {
    INFO("case: " << c.name);
    RawSocket s(d.port());
    REQUIRE(s.send_all(c.start));
    std::size_t sent = c.start.size();
    const std::size_t budget = c.status == 414 ? (200u << 20) : (100u << 20);
    int lines = 0;
    while (sent < budget && (c.repeated.size() > 9000 || lines < 30000)) {
      if (!s.send_all(c.repeated)) break;  // the daemon closed the connection
      sent += c.repeated.size();
      ++lines;
    }
    bool closed = false;
    const std::string data = read_until_close(s, 5000, &closed);
    INFO("answer: " << data.substr(0, 300) << " after " << sent << " bytes sent");
    const RawResponse r = parse_raw_response(data);
    REQUIRE(r.status == c.status);
    REQUIRE(r.headers.count("x-request-id") == 1);
    REQUIRE(closed);
    // Refused within the limits, not after buffering what was sent.
    REQUIRE(sent < (16u << 20));
  }
  const long after = rss_kib(d.pid());
  INFO("RSS before " << before << " KiB, after " << after << " KiB");
  REQUIRE(after - before < 16 * 1024);
  httplib::Client client("127.0.0.1", d.port());
  REQUIRE(client.Get("/livez")->status == 200);
}

TEST_CASE("net: pipelined requests get an answer and a prompt close, not a keep-alive stall",
          "[hostile][net]") {
  TempDir tmp;
  DaemonProcess d((tmp.path / "data").string(), {"--workers", "0"}, (tmp.path / "d.log").string());
  RawSocket s(d.port());
  const auto t0 = Clock::now();
  REQUIRE(s.send_all("GET /livez HTTP/1.1\r\nHost: h\r\n\r\nGET /readyz HTTP/1.1\r\nHost: h\r\n\r\n"));
  bool closed = false;
  const std::string data = read_until_close(s, 8000, &closed);
  const double seconds = std::chrono::duration<double>(Clock::now() - t0).count();
  INFO("answer: " << data.substr(0, 300) << " after " << seconds << " s");
  const RawResponse r = parse_raw_response(data);
  REQUIRE(r.status == 200);
  REQUIRE(r.headers.count("connection") == 1);
  REQUIRE(r.headers.at("connection") == "close");
  REQUIRE(closed);
  REQUIRE(seconds < 2.0);  // httplib's keep-alive wait is 5 s
  // A single request on a keep-alive connection is not affected.
  RawSocket k(d.port());
  REQUIRE(k.send_all("GET /livez HTTP/1.1\r\nHost: h\r\n\r\n"));
  const std::string one = read_until(k, "\"ok\"", 3000);
  REQUIRE(parse_raw_response(one).status == 200);
  REQUIRE(one.find("Connection: close") == std::string::npos);
}
