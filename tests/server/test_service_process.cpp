// Tests that control the brdfmapd process itself: restart and kill -9 persistence, SIGTERM
// keeping queued jobs, the bounded queue (503), bearer tokens, upload limits and the command
// line. Each starts its own daemon on an ephemeral loopback port with its own data directory.
#include <catch2/catch.hpp>

#include <filesystem>
#include <fstream>
#include <iterator>
#include <map>
#include <sstream>
#include <thread>

#include "service_harness.h"

using namespace brdfmap::service_test;
using nlohmann::json;

namespace {

std::string post_id(httplib::Client& client, const std::string& body, int expected = 202) {
  const auto res = client.Post((std::string("/v1/fits?") + kFastFit).c_str(), body, "text/csv");
  REQUIRE(res);
  INFO(res->body);
  REQUIRE(res->status == expected);
  return json::parse(res->body).at("id");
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
  CHECK(counts.count(9) == 1);
  // The render threads and the upload lane's (one of each per slot), and no other.
  CHECK(counts.at(9) == 2 * 3);
  CHECK(counts.count(0) == 1);  // the connection threads keep the normal priority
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
