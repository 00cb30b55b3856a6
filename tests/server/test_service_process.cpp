// Tests that control the brdfmapd process itself: restart and kill -9 persistence, SIGTERM
// keeping queued jobs, the bounded queue (503), bearer tokens, upload limits and the command
// line. Each starts its own daemon on an ephemeral loopback port with its own data directory.
#include <catch2/catch.hpp>

#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/resource.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <map>
#include <sstream>
#include <thread>
#include <vector>

#include "service_harness.h"

using namespace brdfmap::service_test;
using nlohmann::json;

namespace {

/// The value of the sample `name` in the daemon's /metrics (one without labels).
double metric_value(httplib::Client& client, const std::string& name) {
  const auto metrics = client.Get("/metrics");
  REQUIRE(metrics);
  REQUIRE(metrics->status == 200);
  const std::string line = "\n" + name + " ";
  const std::size_t at = metrics->body.find(line);
  REQUIRE(at != std::string::npos);
  return std::stod(metrics->body.substr(at + line.size()));
}

std::string post_id(httplib::Client& client, const std::string& body, int expected = 202) {
  const auto res = client.Post((std::string("/v1/fits?") + kFastFit).c_str(), body, "text/csv");
  REQUIRE(res);
  INFO(res->body);
  REQUIRE(res->status == expected);
  return json::parse(res->body).at("id");
}

/// A loopback connection to `port` with a small receive buffer that has sent `GET path` (and
/// reads nothing yet): a client that does not read its response.
int send_get(int port, const std::string& path) {
  const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
  REQUIRE(fd >= 0);
  const int small = 4096;
  ::setsockopt(fd, SOL_SOCKET, SO_RCVBUF, &small, sizeof(small));
  sockaddr_in address{};
  address.sin_family = AF_INET;
  address.sin_port = htons(static_cast<std::uint16_t>(port));
  address.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  REQUIRE(::connect(fd, reinterpret_cast<const sockaddr*>(&address), sizeof(address)) == 0);
  const std::string request = "GET " + path + " HTTP/1.1\r\nHost: 127.0.0.1\r\n\r\n";
  const ssize_t sent = ::send(fd, request.data(), request.size(), MSG_NOSIGNAL);
  REQUIRE(sent == static_cast<ssize_t>(request.size()));
  return fd;
}

/// Reads the head of the response on `fd` (and perhaps the first bytes of its body), no more.
std::string read_head(int fd) {
  std::string head;
  while (head.find("\r\n\r\n") == std::string::npos && head.size() < 65536) {
    char buffer[512];
    const ssize_t got = ::recv(fd, buffer, sizeof(buffer), 0);
    REQUIRE(got > 0);
    head.append(buffer, static_cast<std::size_t>(got));
  }
  return head;
}

}  // namespace

TEST_CASE("process: finished fits survive a SIGTERM restart unchanged", "[process]") {
  TempDir dir("brdfmapd-restart");
  const std::string data = dir.path() + "/var";
  std::string id, result, table;
  {
    Daemon daemon(data, {"--workers", "1"});
    auto client = make_client(daemon.port());
    id = post_id(*client, synthetic_csv(10));
    const json done = wait_finished(*client, id);
    REQUIRE(done.at("status") == "succeeded");
    result = done.at("result").dump();
    table = client->Get(("/v1/fits/" + id + "/table?theta_step=30&phi_step=90").c_str())->body;
    CHECK(daemon.terminate() == 0);
  }
  Daemon again(data, {"--workers", "1"});
  auto client = make_client(again.port());
  const auto res = client->Get(("/v1/fits/" + id).c_str());
  REQUIRE(res);
  REQUIRE(res->status == 200);
  const json doc = json::parse(res->body);
  CHECK(doc.at("status") == "succeeded");
  CHECK(doc.at("result").dump() == result);
  CHECK(client->Get(("/v1/fits/" + id + "/table?theta_step=30&phi_step=90").c_str())->body == table);
}

TEST_CASE("process: previews and upload parses are made on --render-slots threads each at --render-nice", "[process]") {
  TempDir dir("brdfmapd-render-nice");
  Daemon daemon(dir.path() + "/var", {"--workers", "1", "--render-slots", "3", "--render-nice", "9"});
  // The nice value of each of the daemon's threads (field 19 of /proc/PID/task/TID/stat).
  const auto nice_counts = [&] {
    std::map<int, int> counts;
    for (const auto& task : std::filesystem::directory_iterator("/proc/" + std::to_string(daemon.pid()) + "/task")) {
      std::ifstream stat(task.path() / "stat");
      std::string text((std::istreambuf_iterator<char>(stat)), std::istreambuf_iterator<char>());
      std::istringstream fields(text.substr(text.rfind(')') + 2));
      std::string field;
      for (int i = 3; i <= 19; ++i) fields >> field;
      ++counts[std::stoi(field)];
    }
    return counts;
  };
  auto client = make_client(daemon.port());
  const std::string id = post_id(*client, synthetic_csv(3));
  REQUIRE(wait_finished(*client, id).at("status") == "succeeded");
  const auto png = client->Get(("/v1/fits/" + id + "/preview.png?size=32").c_str());
  REQUIRE(png);
  REQUIRE(png->status == 200);
  CHECK(png->body.compare(0, 8, "\x89PNG\r\n\x1a\n") == 0);
  const auto counts = nice_counts();
  INFO("threads per nice value: " << json(counts).dump());
  // Counted from the daemon's own nice value (this test's, which it inherits): the render
  // threads and the upload lane's stay 9 steps below the connection threads also when the
  // tests run under `nice`, and the fit worker 10 steps (19 at most).
  const int base = getpriority(PRIO_PROCESS, 0);
  const int lowered = std::min(19, base + 9);
  REQUIRE(lowered != base);
  CHECK(counts.count(lowered) == 1);
  // The render threads and the upload lane's (one of each per slot), and no other.
  CHECK(counts.at(lowered) == 2 * 3 + (std::min(19, base + 10) == lowered ? 1 : 0));
  CHECK(counts.count(base) == 1);  // the connection threads keep the daemon's priority
  CHECK(counts.count(std::min(19, base + 10)) == 1);  // the fit worker
}

TEST_CASE("process: accepted jobs survive kill -9 and run after the restart", "[process]") {
  TempDir dir("brdfmapd-crash");
  const std::string data = dir.path() + "/var";
  std::string first, second;
  {
    // --workers 0: jobs are stored and stay queued, so the crash surely hits unfinished jobs.
    Daemon daemon(data, {"--workers", "0"});
    auto client = make_client(daemon.port());
    first = post_id(*client, synthetic_csv(11));
    second = post_id(*client, synthetic_csv(12));
    CHECK(json::parse(client->Get(("/v1/fits/" + first).c_str())->body).at("status") == "queued");
    daemon.kill_hard();
  }
  Daemon again(data, {"--workers", "1"});
  auto client = make_client(again.port());
  for (const auto& id : {first, second}) {
    const json done = wait_finished(*client, id);
    INFO(done.dump());
    CHECK(done.at("status") == "succeeded");
    CHECK(done.at("attempts") == 1);
  }
}

TEST_CASE("process: SIGTERM keeps queued jobs for the next start", "[process]") {
  TempDir dir("brdfmapd-term");
  const std::string data = dir.path() + "/var";
  std::string id;
  {
    Daemon daemon(data, {"--workers", "0"});
    auto client = make_client(daemon.port());
    id = post_id(*client, synthetic_csv(13));
    CHECK(daemon.terminate() == 0);
    CHECK(daemon.log().find("stopping") != std::string::npos);
  }
  Daemon again(data, {"--workers", "0"});
  auto client = make_client(again.port());
  const auto res = client->Get(("/v1/fits/" + id).c_str());
  REQUIRE(res);
  CHECK(json::parse(res->body).at("status") == "queued");
  // Results of an unfinished fit are a 409 problem.
  const auto table = client->Get(("/v1/fits/" + id + "/table").c_str());
  REQUIRE(table);
  CHECK(table->status == 409);
  CHECK(table->get_header_value("Content-Type") == "application/problem+json");
}

TEST_CASE("process: SIGTERM lets a request in flight finish with an answer", "[process]") {
  TempDir dir("brdfmapd-inflight");
  Daemon daemon(dir.path() + "/var", {"--workers", "0"});
  int waiting_status = 0;
  std::string waiting_body;
  std::thread request([&] {
    auto client = make_client(daemon.port());
    // With no worker the fit never finishes: the request waits until the stop releases it.
    const auto res = client->Post((std::string("/v1/fits?") + kFastFit).c_str(),
                                  {{"Prefer", "wait=30"}}, synthetic_csv(14), "text/csv");
    if (res) {
      waiting_status = res->status;
      waiting_body = res->body;
    }
  });
  // Let the upload arrive and start waiting before the signal.
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(20);
  while (make_client(daemon.port())->Get("/v1/fits")->body.find("\"queued\"") == std::string::npos &&
         std::chrono::steady_clock::now() < deadline) {
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  const auto before = std::chrono::steady_clock::now();
  CHECK(daemon.terminate() == 0);
  request.join();
  REQUIRE(waiting_status == 202);
  CHECK(json::parse(waiting_body).at("status") == "queued");
  // The stop did not sit out the 30 s wait.
  CHECK(std::chrono::steady_clock::now() - before < std::chrono::seconds(20));
}

TEST_CASE("process: a full queue answers 503 with Retry-After, never a hang", "[process]") {
  TempDir dir("brdfmapd-queue");
  Daemon daemon(dir.path() + "/var", {"--workers", "0", "--queue-size", "2"});
  auto client = make_client(daemon.port());
  const std::string a = post_id(*client, synthetic_csv(20));
  post_id(*client, synthetic_csv(21));
  const auto full = client->Post((std::string("/v1/fits?") + kFastFit).c_str(), synthetic_csv(22), "text/csv");
  REQUIRE(full);
  CHECK(full->status == 503);
  CHECK(full->get_header_value("Retry-After") == "5");
  CHECK(full->get_header_value("Content-Type") == "application/problem+json");
  const auto problems = SpecChecker::instance().check("/v1/fits", "POST", full);
  INFO(join_problems(problems));
  CHECK(problems.empty());
  // Cancelling a queued job frees its place.
  const auto cancelled = client->Delete(("/v1/fits/" + a).c_str());
  REQUIRE(cancelled);
  CHECK(cancelled->status == 200);
  CHECK(json::parse(cancelled->body).at("status") == "cancelled");
  post_id(*client, synthetic_csv(22));
  const std::string metrics = client->Get("/metrics")->body;
  CHECK(metrics.find("brdfmap_queue_depth 2") != std::string::npos);
  CHECK(metrics.find("status=\"503\"") != std::string::npos);
}

TEST_CASE("process: an upload that finds every parse slot busy is refused 503 busy and not stored",
          "[process]") {
  TempDir dir("brdfmapd-lane-busy");
  // One parse slot, no wait for it (--render-wait 0): an upload that arrives while another is
  // being parsed is refused whatever the machine's speed, as long as that parse still runs;
  // at the lowest priority (--render-nice 19) a loaded machine only makes it run longer.
  Daemon daemon(dir.path() + "/var",
                {"--workers", "0", "--render-slots", "1", "--render-wait", "0", "--render-nice",
                 "19"});
  auto watcher = make_client(daemon.port());
  watcher->set_keep_alive(true);
  const auto gauge = [&watcher](const std::string& name) { return metric_value(*watcher, name); };
  CHECK(gauge("brdfmap_upload_slots_in_use") == 0);
  CHECK(gauge("brdfmap_upload_slots_waiting") == 0);

  // A scattered table of 48 MB: its parse takes about a second on a fast idle core (2.8 s for
  // the whole POST on a loaded 2-core machine), against the few milliseconds between seeing it
  // start and the next upload asking for a slot.
  std::string large = "theta_i,phi_i,theta_o,phi_o,r,g,b\n";
  large.reserve(48u << 20);
  char row[96];
  for (unsigned i = 0; large.size() < (48u << 20) - sizeof(row); ++i) {
    const int length = std::snprintf(row, sizeof(row), "%u.%u,%u.5,%u.25,%u.75,0.%04u,0.%04u,0.%04u\n",
                                     i % 80, i % 7, (i * 7) % 360, (i * 13) % 80, (i * 31) % 360,
                                     i % 9973, (i * 3) % 9973, (i * 5) % 9973);
    large.append(row, static_cast<std::size_t>(length));
  }
  int large_status = 0;
  std::string large_body;
  std::thread uploader([&] {
    auto client = make_client(daemon.port());
    const auto res = client->Post("/v1/fits?name=large", large, "text/csv");
    if (!res) return;
    large_status = res->status;
    large_body = res->body;
  });
  auto refused_client = make_client(daemon.port());
  refused_client->set_keep_alive(true);
  REQUIRE(refused_client->Get("/livez"));  // connected before the parse starts
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(120);
  bool parsing = false;
  while (!parsing && std::chrono::steady_clock::now() < deadline) {
    parsing = gauge("brdfmap_upload_slots_in_use") == 1;
    if (!parsing) std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  REQUIRE(parsing);
  const auto refused =
      refused_client->Post((std::string("/v1/fits?") + kFastFit).c_str(), synthetic_csv(30), "text/csv");
  uploader.join();
  REQUIRE(refused);
  INFO(refused->body);
  CHECK(refused->status == 503);
  CHECK(refused->get_header_value("Content-Type") == "application/problem+json");
  CHECK(refused->get_header_value("Retry-After") == "2");
  const json problem = json::parse(refused->body);
  CHECK(problem.at("type").get<std::string>().find("busy") != std::string::npos);
  CHECK(problem.at("detail").get<std::string>().find("busy") != std::string::npos);
  const auto problems = SpecChecker::instance().check("/v1/fits", "POST", refused);
  INFO(join_problems(problems));
  CHECK(problems.empty());

  INFO(large_body.substr(0, 300));
  REQUIRE(large_status == 202);
  const std::string large_id = json::parse(large_body).at("id");
  // Nothing was stored for the refused upload: the only job is the large one.
  const auto listed = watcher->Get("/v1/fits");
  REQUIRE(listed);
  REQUIRE(listed->status == 200);
  const json jobs = json::parse(listed->body).at("fits");
  REQUIRE(jobs.size() == 1);
  CHECK(jobs[0].at("id") == large_id);
  CHECK(gauge("brdfmap_jobs_stored") == 1);
  CHECK(gauge("brdfmap_upload_slots_in_use") == 0);
  // The slot is free again: the same upload is taken now.
  post_id(*refused_client, synthetic_csv(30));
  CHECK(gauge("brdfmap_jobs_stored") == 2);
}

TEST_CASE("process: identical exports asked while one is made are made once, the same bytes for all",
          "[process]") {
  TempDir dir("brdfmapd-export-flight");
  Daemon daemon(dir.path() + "/var",
                {"--workers", "1", "--render-wait", "60", "--request-timeout", "300"});
  auto client = make_client(daemon.port());
  client->set_keep_alive(true);
  const std::string id = post_id(*client, synthetic_csv(31));
  REQUIRE(wait_finished(*client, id).at("status") == "succeeded");
  const auto metric = [&client](const std::string& name) { return metric_value(*client, name); };
  const std::string path = "/v1/fits/" + id + "/export?to=merl";

  // A client that reads only the head of a MERL export (35 MB, never cached): its table holds
  // the one send slot kept for such bodies until the connection is closed, so the next MERL
  // export cannot be made before that, and every identical request meanwhile joins it.
  const int holder = send_get(daemon.port(), path);
  const std::string held = read_head(holder);
  INFO(held.substr(0, 300));
  REQUIRE(held.rfind("HTTP/1.1 200", 0) == 0);

  const double shared_before = metric("brdfmap_exports_shared_total");
  // Of the four that ask now, one never reads either: the three others still get the whole
  // table while it holds its connection open, for the four share one table and its one slot.
  const int idle = send_get(daemon.port(), path);
  constexpr int kReaders = 3;
  std::vector<int> status(kReaders, 0);
  std::vector<std::string> bodies(kReaders), notes(kReaders);
  std::vector<std::thread> threads;
  for (int i = 0; i < kReaders; ++i) {
    threads.emplace_back([&, i] {
      auto own = make_client(daemon.port());
      const auto res = own->Get(path.c_str());
      if (!res) return;
      status[static_cast<std::size_t>(i)] = res->status;
      bodies[static_cast<std::size_t>(i)] = res->body;
      notes[static_cast<std::size_t>(i)] = res->get_header_value("X-Export-Notes");
    });
  }
  // All but the first of the four wait for the first's export, which waits for the send slot.
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(50);
  double waiting = 0;
  while (waiting < kReaders && std::chrono::steady_clock::now() < deadline) {
    waiting = metric("brdfmap_exports_waiting");
    if (waiting < kReaders) std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  ::close(holder);  // its table goes, and the slot with it
  for (auto& thread : threads) thread.join();
  const std::string idle_head = read_head(idle);
  ::close(idle);
  REQUIRE(waiting == kReaders);
  for (int i = 0; i < kReaders; ++i) {
    INFO("client " << i << ": " << bodies[static_cast<std::size_t>(i)].substr(0, 300));
    REQUIRE(status[static_cast<std::size_t>(i)] == 200);
    CHECK(bodies[static_cast<std::size_t>(i)].size() == 34992012u);  // a MERL table
    CHECK(bodies[static_cast<std::size_t>(i)] == bodies[0]);
    CHECK(notes[static_cast<std::size_t>(i)] == notes[0]);
  }
  INFO(idle_head.substr(0, 300));
  CHECK(idle_head.rfind("HTTP/1.1 200", 0) == 0);
  // One export made for the four (before: four, each waiting for the slot in turn).
  CHECK(metric("brdfmap_exports_shared_total") - shared_before == kReaders);
  CHECK(metric("brdfmap_exports_waiting") == 0);
}

TEST_CASE("process: the bearer token guards everything but the probes and the page, and stays out of the log",
          "[process]") {
  TempDir dir("brdfmapd-token");
  const std::string token = "s3cret-token-value";
  const std::string token_file = dir.path() + "/token";
  std::ofstream(token_file) << token << "\n";
  Daemon daemon(dir.path() + "/var", {"--token-file", token_file});
  auto anonymous = make_client(daemon.port());
  for (const char* path : {"/v1/fits", "/metrics", "/v1/fits/0123456789abcdef"}) {
    const auto res = anonymous->Get(path);
    REQUIRE(res);
    INFO(path);
    CHECK(res->status == 401);
    CHECK(res->get_header_value("WWW-Authenticate").rfind("Bearer", 0) == 0);
    CHECK(res->get_header_value("Content-Type") == "application/problem+json");
  }
  CHECK(anonymous->Get("/livez")->status == 200);
  CHECK(anonymous->Get("/readyz")->status == 200);
  // The viewer's page holds no data and asks for the token itself; only GET / is open.
  CHECK(anonymous->Get("/")->status == 200);
  CHECK(anonymous->Post("/", "x", "text/plain")->status == 401);
  auto wrong = make_client(daemon.port(), "not-the-token");
  CHECK(wrong->Get("/v1/fits")->status == 401);
  auto right = make_client(daemon.port(), token);
  CHECK(right->Get("/v1/fits")->status == 200);
  const std::string id = post_id(*right, synthetic_csv(30));
  CHECK(right->Get(("/v1/fits/" + id).c_str())->status == 200);
  CHECK(daemon.log().find(token) == std::string::npos);
  // The environment variable works the same way.
  Daemon env_daemon(dir.path() + "/var2", {}, {{"BRDFMAP_TOKEN", token}});
  CHECK(make_client(env_daemon.port())->Get("/v1/fits")->status == 401);
  CHECK(make_client(env_daemon.port(), token)->Get("/v1/fits")->status == 200);
}

TEST_CASE("process: bodies over --max-upload-bytes are 413, with or without Content-Length",
          "[process]") {
  TempDir dir("brdfmapd-limit");
  Daemon daemon(dir.path() + "/var", {"--max-upload-bytes", "4096"});
  auto client = make_client(daemon.port());
  const std::string big = synthetic_csv();
  REQUIRE(big.size() > 4096);
  const auto sized = client->Post("/v1/fits", big, "text/csv");
  REQUIRE(sized);
  CHECK(sized->status == 413);
  CHECK(sized->get_header_value("Content-Type") == "application/problem+json");
  // Chunked: no Content-Length for the early check; the counting reader stops it.
  auto chunked_client = make_client(daemon.port());
  const auto chunked = chunked_client->Post(
      "/v1/fits",
      [&big](size_t offset, httplib::DataSink& sink) {
        const size_t n = std::min<size_t>(1024, big.size() - offset);
        sink.write(big.data() + offset, n);
        if (offset + n == big.size()) sink.done();
        return true;
      },
      "text/csv");
  if (chunked) CHECK(chunked->status == 413);
  CHECK(make_client(daemon.port())->Get("/livez")->status == 200);
}

TEST_CASE("process: the command line and environment are validated strictly", "[process]") {
  const auto help = run_daemon({"--help"});
  CHECK(help.exit_code == 0);
  for (const char* flag : {"--host", "--port", "--data-dir", "--workers", "--queue-size", "--token-file",
                           "--max-upload-bytes", "--max-preview-px", "--max-components", "--max-lights",
                           "--request-timeout"}) {
    INFO(flag);
    CHECK(help.output.find(flag) != std::string::npos);
  }
  const auto version = run_daemon({"--version"});
  CHECK(version.exit_code == 0);
  CHECK(version.output.rfind("brdfmapd ", 0) == 0);
  CHECK(help.output.find("--version") != std::string::npos);
  const auto unknown = run_daemon({"--colour", "red"});
  CHECK(unknown.exit_code == 2);
  CHECK(unknown.output.find("--colour") != std::string::npos);
  CHECK(run_daemon({"--port", "http"}).exit_code == 2);
  CHECK(run_daemon({"--workers"}).exit_code == 2);
  CHECK(run_daemon({"--port", "1", "--port", "2"}).exit_code == 2);
  CHECK(run_daemon({}, {{"BRDFMAP_PORT", "99999"}}).exit_code == 2);
  CHECK(run_daemon({"--token-file", "/nonexistent/token"}).exit_code == 2);
}
