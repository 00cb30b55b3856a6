// Hostile HTTP input against the real brdfmapd on loopback (issue 7). Every case expects the
// status api/openapi.yaml documents, an application/problem+json body, and a daemon that is
// still alive and answering afterwards.
#include <zlib.h>

#include <algorithm>
#include <atomic>
#include <catch2/catch.hpp>
#include <httplib.h>
#include <nlohmann/json.hpp>

#include "hostile/daemon_process.h"

namespace {

using brdfmap::testing::DaemonProcess;
using brdfmap::testing::make_temp_dir;
using brdfmap::testing::parse_raw_response;
using brdfmap::testing::raw_exchange;
using brdfmap::testing::RawResponse;
using brdfmap::testing::RawSocket;

constexpr std::size_t kLimit = 1 << 20;  // --max-upload-bytes of the test daemon

/// A daemon with a 1 MiB body limit, no fit workers (nothing here needs a fit to run), a short
/// request timeout and a few connection threads.
struct Fixture {
  std::filesystem::path dir = make_temp_dir("brdfmap-hostile");
  DaemonProcess daemon;
  explicit Fixture(std::vector<std::string> extra = {})
      : daemon((dir / "data").string(), with_defaults(std::move(extra)), (dir / "daemon.log").string()) {}
  ~Fixture() {
    daemon.stop();
    std::error_code ec;
    std::filesystem::remove_all(dir, ec);
  }
  static std::vector<std::string> with_defaults(std::vector<std::string> extra) {
    std::vector<std::string> args = {"--max-upload-bytes", std::to_string(kLimit),
                                     "--request-timeout", "5", "--http-threads", "8"};
    if (std::find(extra.begin(), extra.end(), "--workers") == extra.end()) {
      args.insert(args.end(), {"--workers", "0"});
    }
    args.insert(args.end(), extra.begin(), extra.end());
    return args;
  }
  int port() const { return daemon.port(); }
};

/// The daemon answers /livez with 200 and its process is still running.
void require_alive(Fixture& f) {
  REQUIRE(f.daemon.alive());
  httplib::Client client("127.0.0.1", f.port());
  client.set_connection_timeout(5);
  client.set_read_timeout(5);
  const auto res = client.Get("/livez");
  REQUIRE(res);
  REQUIRE(res->status == 200);
}

/// `r` is a problem document with the given status.
void require_problem(const RawResponse& r, int status) {
  INFO("status " << r.status << ", body: " << r.body.substr(0, 300));
  REQUIRE(r.status == status);
  REQUIRE(r.headers.count("content-type"));
  REQUIRE(r.headers.at("content-type").find("application/problem+json") == 0);
  const auto doc = nlohmann::json::parse(r.body);
  REQUIRE(doc.at("status").get<int>() == status);
  REQUIRE(doc.at("detail").is_string());
  REQUIRE(doc.at("type").is_string());
}

void require_problem(const httplib::Result& res, int status) {
  REQUIRE(res);
  INFO("status " << res->status << ", body: " << res->body.substr(0, 300));
  REQUIRE(res->status == status);
  REQUIRE(res->get_header_value("Content-Type").find("application/problem+json") == 0);
  const auto doc = nlohmann::json::parse(res->body);
  REQUIRE(doc.at("status").get<int>() == status);
}

std::string post_head(const std::string& extra_headers, const std::string& target = "/v1/fits") {
  return "POST " + target + " HTTP/1.1\r\nHost: 127.0.0.1\r\nContent-Type: text/csv\r\n" +
         extra_headers + "\r\n";
}

/// Streams a chunked body from `next_chunk` until it returns "" or the server answers/closes;
/// returns the parsed answer and how many body bytes were sent.
RawResponse stream_chunked(int port, const std::string& head,
                           const std::function<std::string()>& next_chunk, std::size_t* sent) {
  RawSocket s(port);
  REQUIRE(s.send_all(head));
  *sent = 0;
  for (;;) {
    if (s.readable(0)) break;  // the server answered early
    const std::string chunk = next_chunk();
    if (chunk.empty()) {
      s.send_all("0\r\n\r\n");
      break;
    }
    char size[32];
    std::snprintf(size, sizeof size, "%zx\r\n", chunk.size());
    if (!s.send_all(size + chunk + "\r\n")) break;
    *sent += chunk.size();
  }
  return parse_raw_response(s.receive_response(20000));
}

}  // namespace

TEST_CASE("hostile: a body over the limit announced by Content-Length is refused before reading",
          "[hostile]") {
  Fixture f;
  RawSocket s(f.port());
  // Only the head is sent: the 413 must come without the server waiting for the body.
  s.send_all(post_head("Content-Length: " + std::to_string(kLimit + 1) + "\r\n"));
  const RawResponse r = parse_raw_response(s.receive_response(5000));
  require_problem(r, 413);
  REQUIRE(r.headers.at("connection") == "close");
  require_alive(f);
}

TEST_CASE("hostile: a body without Content-Length or chunked encoding is refused with 411",
          "[hostile]") {
  Fixture f;
  RawSocket s(f.port());
  s.send_all(post_head(""));
  s.send_all(std::string(kLimit * 2, 'x'));  // would be read "until close" by a naive server
  require_problem(parse_raw_response(s.receive_response(5000)), 411);
  require_alive(f);
}

TEST_CASE("hostile: a chunked body past the limit is cut off with 413", "[hostile]") {
  Fixture f;
  std::size_t sent = 0;
  const std::string chunk(64 * 1024, '1');
  std::size_t produced = 0;
  const RawResponse r = stream_chunked(
      f.port(), post_head("Transfer-Encoding: chunked\r\n"),
      [&]() -> std::string {
        // Why a cap: the test must end even if the server reads forever (it then fails).
        if (produced > 16 * kLimit) return "";
        produced += chunk.size();
        return chunk;
      },
      &sent);
  require_problem(r, 413);
  REQUIRE(sent < 16 * kLimit);
  require_alive(f);
}

TEST_CASE("hostile: a gzip body that would inflate past the limit is refused with 415",
          "[hostile]") {
  Fixture f;
  // 64 MiB of zeros deflate to about 64 KiB: small on the wire, 64 times the limit inflated.
  const std::string plain(64u << 20, '\0');
  z_stream z{};
  REQUIRE(deflateInit2(&z, 9, Z_DEFLATED, 31, 9, Z_DEFAULT_STRATEGY) == Z_OK);  // 31: gzip
  std::string packed(deflateBound(&z, plain.size()), '\0');
  z.next_in = reinterpret_cast<Bytef*>(const_cast<char*>(plain.data()));
  z.avail_in = static_cast<uInt>(plain.size());
  z.next_out = reinterpret_cast<Bytef*>(packed.data());
  z.avail_out = static_cast<uInt>(packed.size());
  REQUIRE(deflate(&z, Z_FINISH) == Z_STREAM_END);
  packed.resize(z.total_out);
  deflateEnd(&z);
  REQUIRE(packed.size() < kLimit);

  const RawResponse r = raw_exchange(
      f.port(), post_head("Content-Encoding: gzip\r\nContent-Length: " +
                          std::to_string(packed.size()) + "\r\n") + packed);
  require_problem(r, 415);
  // The same body chunked must not get past the check either.
  std::size_t sent = 0;
  bool done = false;
  const RawResponse chunked = stream_chunked(
      f.port(), post_head("Content-Encoding: gzip\r\nTransfer-Encoding: chunked\r\n"),
      [&]() -> std::string {
        if (done) return "";
        done = true;
        return packed;
      },
      &sent);
  require_problem(chunked, 415);
  require_alive(f);
}

TEST_CASE("hostile: slow clients sending one byte a second do not starve other clients",
          "[hostile]") {
  Fixture f;
  std::atomic<bool> stop{false};
  std::atomic<int> slow_bytes{0};
  std::vector<std::thread> slow;
  constexpr int kSlowClients = 4;  // below --http-threads 8: the documented capacity
  for (int k = 0; k < kSlowClients; ++k) {
    slow.emplace_back([&, k] {
      RawSocket s(f.port());
      const std::string head = post_head("Content-Length: 100\r\nX-Slow: " + std::to_string(k) + "\r\n");
      for (std::size_t i = 0; i < head.size() && !stop; ++i) {
        if (!s.send_all(head.substr(i, 1))) break;
        ++slow_bytes;
        for (int t = 0; t < 10 && !stop; ++t) std::this_thread::sleep_for(std::chrono::milliseconds(100));
      }
    });
  }
  // While the slow clients trickle, ordinary requests are answered promptly.
  std::this_thread::sleep_for(std::chrono::milliseconds(500));
  httplib::Client client("127.0.0.1", f.port());
  client.set_connection_timeout(2);
  client.set_read_timeout(2);
  int answered = 0;
  const auto start = std::chrono::steady_clock::now();
  while (std::chrono::steady_clock::now() - start < std::chrono::seconds(4)) {
    const auto res = client.Get("/readyz");
    if (res && res->status == 200) ++answered;
    const auto bad = client.Get("/v1/fits?bogus=1");
    require_problem(bad, 400);
    std::this_thread::sleep_for(std::chrono::milliseconds(200));
  }
  stop = true;
  for (auto& t : slow) t.join();
  REQUIRE(slow_bytes >= kSlowClients * 3);  // the slow clients really were connected
  REQUIRE(answered >= 10);
  require_alive(f);
}

TEST_CASE("hostile: malformed headers get a 400 problem or a closed connection, never a crash",
          "[hostile]") {
  Fixture f;
  struct Case {
    const char* name;
    std::string request;
  };
  const std::vector<Case> cases = {
      {"Content-Length not a number", post_head("Content-Length: 12abc\r\n") + "theta_i"},
      {"negative Content-Length", post_head("Content-Length: -5\r\n")},
      {"Content-Length overflow", post_head("Content-Length: 99999999999999999999999\r\n")},
      {"two different Content-Lengths", post_head("Content-Length: 5\r\nContent-Length: 500000\r\n") + "hello"},
      {"unknown Transfer-Encoding", post_head("Transfer-Encoding: gzip, chunked\r\n") + "0\r\n\r\n"},
      {"bad chunk size", post_head("Transfer-Encoding: chunked\r\n") + "zz\r\nhello\r\n0\r\n\r\n"},
      {"huge header line", "GET /livez HTTP/1.1\r\nHost: 127.0.0.1\r\nX-Big: " + std::string(70000, 'a') + "\r\n\r\n"},
      {"NUL in Content-Type", [] {
         const char raw[] = "POST /v1/fits HTTP/1.1\r\nHost: 127.0.0.1\r\nContent-Type: text/csv\0x\r\nContent-Length: 1\r\n\r\nx";
         return std::string(raw, sizeof raw - 1);
       }()},
      {"bare LF line endings", "GET /livez HTTP/1.1\nHost: 127.0.0.1\nX-A: \r\r\n\n"},
      {"garbage request line", "\x01\x02\x03 NOT HTTP\r\n\r\n"},
      {"unsupported HTTP version", "GET /livez HTTP/9.9\r\nHost: 127.0.0.1\r\n\r\n"},
      {"bad Range", "GET /livez HTTP/1.1\r\nHost: 127.0.0.1\r\nRange: bytes=99999999-1,-,5-2\r\n\r\n"},
      {"bad Prefer", post_head("Content-Length: 0\r\nPrefer: wait=banana\r\n")},
      {"bad X-Request-ID is replaced", "GET /nothing HTTP/1.1\r\nHost: 127.0.0.1\r\nX-Request-ID: a\x7f\x01<script>\r\n\r\n"},
  };
  // httplib skips a header line without a colon; the request itself is fine, so 200 is right.
  {
    const RawResponse r = raw_exchange(f.port(), "GET /livez HTTP/1.1\r\nHost 127.0.0.1\r\nBroken\r\n\r\n");
    REQUIRE((r.status == 200 || r.status == 400));
    // httplib 0.11.4 has no limit on the number of headers (each line is bounded, and the
    // read timeout bounds the time): 5,000 headers are read and the request answered.
    std::string many = "GET /livez HTTP/1.1\r\nHost: 127.0.0.1\r\n";
    for (int i = 0; i < 5000; ++i) many += "X-H" + std::to_string(i) + ": v\r\n";
    const RawResponse m = raw_exchange(f.port(), many + "\r\n");
    REQUIRE((m.status == 200 || m.status == 431 || m.status == 400));
  }
  int problems = 0, closed = 0;
  for (const auto& c : cases) {
    INFO("case: " << c.name);
    const RawResponse r = raw_exchange(f.port(), c.request, 5000);
    if (r.status == 0) {
      ++closed;  // httplib drops a request it cannot parse without answering
    } else {
      REQUIRE(r.status >= 400);
      REQUIRE(r.status < 500);
      require_problem(r, r.status);
      ++problems;
      if (r.headers.count("x-request-id")) {
        const std::string& rid = r.headers.at("x-request-id");
        REQUIRE(rid.find('<') == std::string::npos);
      }
    }
    require_alive(f);
  }
  WARN("malformed requests: " << problems << " answered with a 4xx problem, " << closed
                              << " closed without an answer");
  // Why every one: the service answers each of these with a 4xx problem (measured: 14 of 14,
  // none closed unanswered); a connection dropped without an answer is a regression to look at.
  REQUIRE(closed == 0);
  REQUIRE(problems == static_cast<int>(cases.size()));
}

TEST_CASE("hostile: path traversal in ids is a 404 and touches nothing", "[hostile]") {
  Fixture f;
  const auto canary = f.dir / "data" / "canary.txt";
  { std::ofstream(canary) << "keep me\n"; }
  const std::vector<std::string> targets = {
      "/v1/fits/..%2F..%2Fcanary.txt", "/v1/fits/..%2fcanary.txt/table",
      "/v1/fits/%2e%2e%2f%2e%2e%2fetc%2fpasswd", "/v1/fits/....//....//etc/passwd",
      "/v1/fits/0123456789abcde%00", "/v1/fits/0123456789ABCDEF", "/v1/fits/..",
      "/v1/fits/%252e%252e%252fcanary.txt/preview.png", "/v1/fits/../../canary.txt"};
  for (const auto& target : targets) {
    for (const char* method : {"GET", "DELETE"}) {
      INFO(method << " " << target);
      const RawResponse r = raw_exchange(
          f.port(), std::string(method) + " " + target + " HTTP/1.1\r\nHost: 127.0.0.1\r\n\r\n");
      REQUIRE(r.status >= 400);
      REQUIRE(r.status < 500);
      require_problem(r, r.status);
      REQUIRE(r.body.find("keep me") == std::string::npos);
      REQUIRE(r.body.find("root:") == std::string::npos);
    }
  }
  REQUIRE(std::filesystem::exists(canary));
  require_alive(f);
}

TEST_CASE("hostile: a forged REMOTE_ADDR header neither authenticates nor reaches the log",
          "[hostile]") {
  const auto token_dir = make_temp_dir("brdfmap-token");
  const auto token_file = token_dir / "token";
  { std::ofstream(token_file) << "s3cret-token-value-0123456789abcdef\n"; }
  Fixture f({"--token-file", token_file.string()});
  const RawResponse r = raw_exchange(
      f.port(), "GET /v1/fits HTTP/1.1\r\nHost: 127.0.0.1\r\nREMOTE_ADDR: 203.0.113.77\r\n"
                "X-Forwarded-For: 203.0.113.77\r\nX-Real-IP: 203.0.113.77\r\n\r\n");
  require_problem(r, 401);
  REQUIRE(r.headers.count("www-authenticate"));
  require_alive(f);
  f.daemon.stop();
  const std::string log = f.daemon.read_log();
  INFO(log);
  REQUIRE(log.find("203.0.113.77") == std::string::npos);
  REQUIRE(log.find("127.0.0.1 \"GET /v1/fits\" 401") != std::string::npos);
  std::filesystem::remove_all(token_dir);
}

TEST_CASE("hostile: unknown, repeated and malformed query options are 400", "[hostile]") {
  Fixture f;
  httplib::Client client("127.0.0.1", f.port());
  const std::string table = brdfmap::testing::small_csv_table();
  for (const char* query :
       {"?bogus=1", "?quality=draft&qualty=high", "?quality=ultra", "?quality=draft&quality=high",
        "?M=abc", "?M=1.5", "?M=", "?M=8&M=9", "?m_components=8", "?prior_weight=nan",
        "?prior_weight=-1", "?prior_weight=1e999", "?tolerance=inf", "?format=exe",
        "?encoding=rot13", "?missing=%00", "?rs=gold", "?per_channel=maybe", "?name="}) {
    INFO(query);
    require_problem(client.Post((std::string("/v1/fits") + query).c_str(), table, "text/csv"), 400);
  }
  require_problem(client.Get("/v1/fits?limit=-3"), 400);
  require_problem(client.Get("/v1/fits?status=zombie"), 400);
  require_problem(client.Get("/livez?x=1"), 400);
  require_alive(f);
}

TEST_CASE("hostile: wrong JSON types in a table upload are 400 bad-table", "[hostile]") {
  Fixture f;
  httplib::Client client("127.0.0.1", f.port());
  for (const char* body :
       {"{\"samples\": \"x\"}", "{\"samples\": [[0, 0, 0, 0, \"a\", 1, 1]]}",
        "{\"samples\": [[0, 0, 0, 0, 1, 1]]}", "{\"samples\": [{\"theta_i\": 0}]}", "[]", "5",
        "null", "{\"samples\": [[0, 0, 0, 0, 1, 1, 1]], \"samples\": 3}",
        "{\"samples\": [[1e999, 0, 0, 0, 1, 1, 1]]}", "{\"samples\": [[0, 0, 0, 0, 1, 1, 1]]",
        "{\"samples\": [[0, 0, 0, 0, true, false, null]]}",
        "{\"samples\": [[0, 0, 0, 0, 1, 1, 1]], \"channels\": {\"a\": []}}"}) {
    INFO(body);
    require_problem(client.Post("/v1/fits", body, "application/json"), 400);
  }
  require_alive(f);
}

TEST_CASE("hostile: huge M, N, grid and image sizes are 400 before any work", "[hostile]") {
  Fixture f;
  httplib::Client client("127.0.0.1", f.port());
  const std::string table = brdfmap::testing::small_csv_table();
  for (const char* query : {"?M=65", "?N=100000", "?M=-1", "?M=2147483648", "?N=1e9",
                            "?theta_bins=100000000", "?phi_bins=-4",
                            "?max_inner_iterations=1000000000000", "?quality=high&M=0&N=65"}) {
    INFO(query);
    require_problem(client.Post((std::string("/v1/fits") + query).c_str(), table, "text/csv"), 400);
  }
  const std::string any_id = "/v1/fits/0123456789abcdef";
  for (const char* target : {"/preview.png?size=100000", "/preview.png?size=-1",
                             "/preview.exr?size=1e9", "/plots/slices.png?size=99999999",
                             "/table?theta_step=0.00001", "/table?phi_step=0"}) {
    INFO(target);
    const auto res = client.Get((any_id + target).c_str());
    require_problem(res, 400);
  }
  require_alive(f);
}

TEST_CASE("hostile: a table with no samples or no observed sample is 400 bad-table", "[hostile]") {
  Fixture f;
  httplib::Client client("127.0.0.1", f.port());
  require_problem(client.Post("/v1/fits", "theta_i,phi_i,theta_o,phi_o,r,g,b\n", "text/csv"), 400);
  require_problem(client.Post("/v1/fits", "", "text/csv"), 400);
  require_problem(client.Post("/v1/fits", "{\"samples\": []}", "application/json"), 400);
  require_problem(client.Post("/v1/fits", "theta_i,phi_i,theta_o,phi_o,r,g,b\n0,0,0,0,nan,nan,nan\n",
                              "text/csv"),
                  400);
  require_problem(client.Post("/v1/fits?format=utia", "", "application/octet-stream"), 400);
  require_problem(client.Post("/v1/fits?format=merl", std::string(12, '\0'), "application/octet-stream"), 400);
  require_alive(f);
}

TEST_CASE("hostile: a table of 50 million rows is refused with 413 and the daemon lives",
          "[hostile]") {
  // The default --max-upload-bytes (64 MiB): the stream is cut off at the real limit.
  const auto dir = make_temp_dir("brdfmap-50m");
  DaemonProcess daemon((dir / "data").string(), {"--workers", "0"}, (dir / "daemon.log").string());
  constexpr std::size_t kRows = 50'000'000;
  const std::string row = "45,0,45,180,0.125,0.125,0.125\n";  // 30 bytes: 1.5 GB in all
  const std::string head = "theta_i,phi_i,theta_o,phi_o,r,g,b\n";

  // Announced: refused from the header alone.
  {
    RawSocket s(daemon.port());
    s.send_all(post_head("Content-Length: " + std::to_string(head.size() + kRows * row.size()) + "\r\n") + head);
    require_problem(parse_raw_response(s.receive_response(10000)), 413);
  }
  // Streamed (chunked): generated on the fly, 2,000 rows per chunk, until the server answers.
  std::size_t rows = 0, sent = 0;
  std::string block;
  for (int i = 0; i < 2000; ++i) block += row;
  bool head_sent = false;
  const RawResponse r = stream_chunked(
      daemon.port(), post_head("Transfer-Encoding: chunked\r\n"),
      [&]() -> std::string {
        if (!head_sent) {
          head_sent = true;
          return head;
        }
        if (rows >= kRows) return "";
        rows += 2000;
        return block;
      },
      &sent);
  require_problem(r, 413);
  REQUIRE(rows < kRows);                  // cut off long before the end
  REQUIRE(sent >= (64u << 20) - block.size());  // ... but only at the limit
  REQUIRE(daemon.alive());
  httplib::Client client("127.0.0.1", daemon.port());
  const auto live = client.Get("/livez");
  REQUIRE(live);
  REQUIRE(live->status == 200);
  daemon.stop();
  std::filesystem::remove_all(dir);
}

TEST_CASE("hostile: a request hidden in a body cut off at the limit is never executed",
          "[hostile]") {
  Fixture f;
  // Every chunk is a valid request line by line; if the server went on parsing the rest of
  // the stream after its 413 (the body is not drained), it would run these as requests.
  std::string smuggled;
  while (smuggled.size() < 60000) smuggled += "DELETE /v1/fits/5555555555555555 HTTP/1.1\r\nHost: x\r\n\r\n";
  std::size_t sent = 0, produced = 0;
  const RawResponse r = stream_chunked(
      f.port(), post_head("Transfer-Encoding: chunked\r\n"),
      [&]() -> std::string {
        if (produced > 4 * kLimit) return "";
        produced += smuggled.size();
        return smuggled;
      },
      &sent);
  require_problem(r, 413);
  INFO("after the 413: " << r.trailing.substr(0, 300));
  REQUIRE(r.trailing.find("HTTP/1.1") == std::string::npos);
  // The same for bodies refused before reading (pre-routing): 415, 413, 411, 401.
  const std::string one = "DELETE /v1/fits/5555555555555555 HTTP/1.1\r\nHost: x\r\n\r\n";
  for (const std::string& head :
       {post_head("Content-Encoding: gzip\r\nContent-Length: " + std::to_string(one.size()) + "\r\n"),
        post_head("Content-Length: " + std::to_string(kLimit + 1) + "\r\n"), post_head("")}) {
    INFO(head);
    const RawResponse refused = raw_exchange(f.port(), head + one, 3000);
    REQUIRE(refused.status >= 400);
    REQUIRE(refused.trailing.find("HTTP/1.1") == std::string::npos);
  }
  f.daemon.stop();
  const std::string log = f.daemon.read_log();
  REQUIRE(log.find("DELETE /v1/fits/5555555555555555") == std::string::npos);
}

TEST_CASE("hostile: evaluate and preview of a real fit refuse hostile bodies and sizes",
          "[hostile]") {
  Fixture f({"--workers", "1"});
  httplib::Client client("127.0.0.1", f.port());
  client.set_read_timeout(120);
  const auto created = client.Post("/v1/fits?quality=draft&M=4&N=4&max_outer_iterations=2",
                                   httplib::Headers{{"Prefer", "wait=60"}},
                                   brdfmap::testing::small_csv_table(), "text/csv");
  REQUIRE(created);
  INFO(created->body.substr(0, 300));
  REQUIRE(created->status == 200);
  const std::string base = "/v1/fits/" + nlohmann::json::parse(created->body).at("id").get<std::string>();
  for (const char* body : {"{\"directions\": [[1e999, 0, 0, 0]]}", "{\"directions\": \"x\"}",
                           "{\"directions\": [[0, 0, 0]]}", "{\"directions\": [[0, 0, 95, 0]]}",
                           "{\"directions\": [[0, 0, 0, 0]], \"extra\": 1}", "[", "1e999"}) {
    INFO(body);
    require_problem(client.Post((base + "/evaluate").c_str(), body, "application/json"), 400);
  }
  for (const char* body : {"theta_i,phi_i,theta_o,phi_o\n1e999,0,0,0\n", "theta_i,phi_i\n1,2\n",
                           "theta_i,phi_i,theta_o,phi_o\nnan,0,0,0\n", ""}) {
    INFO(body);
    require_problem(client.Post((base + "/evaluate").c_str(), body, "text/csv"), 400);
  }
  for (const char* query : {"?size=100000", "?size=0", "?light=1e999,0", "?exposure=1e999",
                            "?tangent=nan", "?source=elsewhere"}) {
    INFO(query);
    require_problem(client.Get((base + "/preview.png" + query).c_str()), 400);
  }
  require_alive(f);
}
