// Hostile input and races against the job store of the real brdfmapd (issue 11): names that
// are not UTF-8, concurrent and racing DELETEs, the bearer scheme's case, ambiguous JSON
// tables and paging through more than 1,000 fits. Nothing refused may leave a file behind, and
// no deleted job may come back after a restart.
#include <algorithm>
#include <atomic>
#include <catch2/catch.hpp>
#include <future>
#include <httplib.h>
#include <nlohmann/json.hpp>
#include <set>

#include "hostile/daemon_process.h"

namespace {

using brdfmap::testing::DaemonProcess;
using brdfmap::testing::make_temp_dir;
using nlohmann::json;

/// A daemon on a fresh data directory that survives restarts (restart() keeps the directory).
struct StoreFixture {
  std::filesystem::path dir = make_temp_dir("brdfmap-store");
  std::filesystem::path data = dir / "data";
  std::vector<std::string> args;
  std::unique_ptr<DaemonProcess> daemon;
  explicit StoreFixture(std::vector<std::string> extra) : args(std::move(extra)) { restart(); }
  ~StoreFixture() {
    daemon.reset();
    std::error_code ec;
    std::filesystem::remove_all(dir, ec);
  }
  void restart() {
    daemon.reset();
    daemon = std::make_unique<DaemonProcess>(data.string(), args, (dir / "daemon.log").string());
  }
  int port() const { return daemon->port(); }
  httplib::Client client(int read_timeout = 30) const {
    httplib::Client c("127.0.0.1", port());
    c.set_connection_timeout(5);
    c.set_read_timeout(read_timeout);
    return c;
  }
  /// Names of the entries under DATA_DIR/jobs (job folders and anything else).
  std::vector<std::string> job_entries() const {
    std::vector<std::string> names;
    for (const auto& e : std::filesystem::directory_iterator(data / "jobs")) {
      names.push_back(e.path().filename().string());
    }
    std::sort(names.begin(), names.end());
    return names;
  }
};

/// A tiny valid CSV table (three observed samples).
const std::string kTinyCsv =
    "theta_i,phi_i,theta_o,phi_o,r,g,b\n0,0,0,0,0.1,0.1,0.1\n30,0,30,180,0.5,0.5,0.5\n"
    "45,0,45,180,0.9,0.9,0.9\n";

/// A table every fit refuses at once (no sample above the horizon): a job that finishes in
/// microseconds, so the loops below hit the moment right after a job finished.
const std::string kHorizonCsv =
    "theta_i,phi_i,theta_o,phi_o,r,g,b\n90,0,90,180,0.5,0.5,0.5\n90,0,90,90,0.5,0.5,0.5\n";

void require_problem(const httplib::Result& res, int status, const std::string& detail_word) {
  REQUIRE(res);
  INFO("status " << res->status << ", body: " << res->body.substr(0, 400));
  REQUIRE(res->status == status);
  REQUIRE(res->get_header_value("Content-Type").find("application/problem+json") == 0);
  const json doc = json::parse(res->body);
  REQUIRE(doc.at("status").get<int>() == status);
  REQUIRE(doc.at("detail").get<std::string>().find(detail_word) != std::string::npos);
}

std::string post_id(const httplib::Result& res) {
  REQUIRE(res);
  INFO("status " << res->status << ", body: " << res->body.substr(0, 400));
  REQUIRE((res->status == 202 || res->status == 200));
  return json::parse(res->body).at("id").get<std::string>();
}

}  // namespace

TEST_CASE("store: a name that is not UTF-8 or holds control characters is refused, nothing stored",
          "[hostile][store]") {
  StoreFixture f({"--workers", "0"});
  auto c = f.client();
  for (const std::string name : {"%ff", "%c3", "ok%80", "%ed%a0%80", "%c0%af", "a%00b", "a%0ab",
                                 "%1b%5b31m", "%7f"}) {
    INFO("name=" << name);
    const auto res = c.Post(("/v1/fits?name=" + name).c_str(), kTinyCsv, "text/csv");
    require_problem(res, 400, "'name'");
    REQUIRE(f.job_entries().empty());  // no upload, no folder, not even briefly left over
  }
  // Valid UTF-8 (with a space and non-ASCII letters) is accepted and comes back unchanged.
  const auto ok = c.Post("/v1/fits?name=caf%C3%A9%20%E6%9D%90", kTinyCsv, "text/csv");
  const std::string id = post_id(ok);
  REQUIRE(json::parse(ok->body).at("source").at("name") == "caf\xc3\xa9 \xe6\x9d\x90");
  REQUIRE(f.job_entries() == std::vector<std::string>{id});
  REQUIRE(std::filesystem::exists(f.data / "jobs" / id / "job.json"));
}

TEST_CASE("store: DELETE right after a job finished never fails and the job stays deleted",
          "[hostile][store]") {
  StoreFixture f({"--workers", "2", "--queue-size", "1000"});
  auto c = f.client();
  constexpr int kRounds = 300;
  int deleted = 0;
  std::set<std::string> ids;
  std::map<int, int> statuses;
  for (int k = 0; k < kRounds; ++k) {
    const std::string id = post_id(c.Post("/v1/fits?name=race", kHorizonCsv, "text/csv"));
    // Poll as a client does; the DELETE follows the first answer that says finished at once.
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(10);
    std::string status;
    do {
      const auto get = c.Get(("/v1/fits/" + id).c_str());
      REQUIRE(get);
      REQUIRE(get->status == 200);
      status = json::parse(get->body).at("status").get<std::string>();
      REQUIRE(std::chrono::steady_clock::now() < deadline);
    } while (status == "queued" || status == "running");
    INFO("round " << k << " job " << id << " " << status);
    REQUIRE(status == "failed");
    const auto del = c.Delete(("/v1/fits/" + id).c_str());
    REQUIRE(del);
    ++statuses[del->status];
    INFO("DELETE answered " << del->status << ": " << del->body.substr(0, 300));
    REQUIRE(del->status == 204);
    ++deleted;
    ids.insert(id);
    REQUIRE(c.Get(("/v1/fits/" + id).c_str())->status == 404);
  }
  REQUIRE(deleted == kRounds);
  // Nothing of a deleted job is left on disk, and a restart brings none back.
  f.restart();
  auto again = f.client();
  const auto list = again.Get("/v1/fits?limit=1000");
  REQUIRE(list);
  REQUIRE(list->status == 200);
  REQUIRE(json::parse(list->body).at("fits").empty());
  REQUIRE(f.job_entries().empty());
}

TEST_CASE("store: three concurrent DELETEs of a queued job: never 500, never resurrected",
          "[hostile][store]") {
  StoreFixture f({"--workers", "0", "--queue-size", "1000", "--http-threads", "8"});
  constexpr int kRounds = 300;
  std::map<int, int> answers;
  std::set<std::string> removed, kept_cancelled;
  for (int k = 0; k < kRounds; ++k) {
    auto c = f.client();
    const std::string id = post_id(c.Post("/v1/fits?name=queued", kTinyCsv, "text/csv"));
    std::atomic<int> go{0};
    std::vector<std::future<int>> deletes;
    for (int t = 0; t < 3; ++t) {
      deletes.push_back(std::async(std::launch::async, [&, id] {
        auto own = f.client();
        go.fetch_add(1);
        while (go.load() < 3) std::this_thread::yield();
        const auto r = own.Delete(("/v1/fits/" + id).c_str());
        if (!r) return -1;
        if (r->status >= 500) return r->status;
        if (r->status == 200) {
          // A cancel answer shows the job cancelled.
          if (json::parse(r->body).at("status") != "cancelled") return -2;
        } else if (r->status != 204 && r->status != 404) {
          return -3;
        } else if (r->status == 404 &&
                   r->get_header_value("Content-Type").find("application/problem+json") != 0) {
          return -4;
        }
        return r->status;
      }));
    }
    int removed_count = 0;
    for (auto& d : deletes) {
      const int status = d.get();
      ++answers[status];
      INFO("round " << k << " job " << id << ": a DELETE answered " << status);
      REQUIRE((status == 200 || status == 204 || status == 404));
      removed_count += status == 204;
    }
    REQUIRE(removed_count <= 1);
    const auto get = c.Get(("/v1/fits/" + id).c_str());
    REQUIRE(get);
    if (removed_count == 1) {
      REQUIRE(get->status == 404);
      removed.insert(id);
    } else {
      REQUIRE(get->status == 200);
      REQUIRE(json::parse(get->body).at("status") == "cancelled");
      kept_cancelled.insert(id);
    }
  }
  WARN("3 concurrent DELETEs x " << kRounds << ": " << answers[200] << " x 200, " << answers[204]
                                 << " x 204, " << answers[404] << " x 404; " << removed.size()
                                 << " jobs removed");
  // After a restart exactly the jobs not removed are there, all cancelled, none queued.
  f.restart();
  auto c = f.client();
  const auto list = c.Get("/v1/fits?limit=1000");
  REQUIRE(list);
  REQUIRE(list->status == 200);
  std::set<std::string> listed;
  // The parsed document must outlive the loop (at() returns a reference into it).
  const json listed_document = json::parse(list->body);
  for (const auto& job : listed_document.at("fits")) {
    INFO("job " << job.dump());
    REQUIRE(job.at("status") == "cancelled");
    listed.insert(job.at("id").get<std::string>());
  }
  REQUIRE(listed == kept_cancelled);
  for (const auto& id : removed) REQUIRE(!std::filesystem::exists(f.data / "jobs" / id));
  const auto entries = f.job_entries();
  REQUIRE(std::set<std::string>(entries.begin(), entries.end()) == kept_cancelled);
}

TEST_CASE("store: the bearer scheme is case-insensitive, the token is not", "[hostile][store]") {
  StoreFixture f({"--workers", "0"});
  // The token comes from the environment of the child: write it to a file instead.
  const auto token_file = f.dir / "token";
  std::ofstream(token_file) << "s3cret-Token\n";
  f.args.insert(f.args.end(), {"--token-file", token_file.string()});
  f.restart();
  auto c = f.client();
  for (const std::string scheme : {"Bearer", "bearer", "BEARER", "bEaReR"}) {
    INFO("scheme " << scheme);
    const auto ok = c.Get("/v1/fits", httplib::Headers{{"Authorization", scheme + " s3cret-Token"}});
    REQUIRE(ok);
    REQUIRE(ok->status == 200);
    const auto wrong = c.Get("/v1/fits", httplib::Headers{{"Authorization", scheme + " s3cret-token"}});
    require_problem(wrong, 401, "not valid");
  }
  require_problem(c.Get("/v1/fits", httplib::Headers{{"Authorization", "Basic s3cret-Token"}}), 401,
                  "not valid");
  require_problem(c.Get("/v1/fits", httplib::Headers{{"Authorization", "bearer"}}), 401, "not valid");
  require_problem(c.Get("/v1/fits"), 401, "Bearer");
}

TEST_CASE("store: a JSON table with a duplicate key or bytes after the document is refused",
          "[hostile][store]") {
  StoreFixture f({"--workers", "0"});
  auto c = f.client();
  const std::string rows = "[[0,0,0,0,0.1],[30,0,30,180,0.5]]";
  const std::string good = "{\"samples\": " + rows + "}";
  struct Case {
    std::string body, word;
  };
  const std::vector<Case> cases = {
      {"{\"samples\": " + rows + ", \"samples\": [[0,0,0,0,9]]}", "duplicate key \"samples\""},
      {"{\"metadata\": {\"a\": \"1\", \"a\": \"2\"}, \"samples\": " + rows + "}", "duplicate key \"a\""},
      {good + std::string(1, '\0'), "NUL"},
      {good + std::string(1, '\0') + "{\"samples\": [[0,0,0,0,9]]}", "NUL"},
      {good + "\n" + std::string(1, '\0'), "NUL"},
      {good + " x", "invalid JSON"},
      {good + good, "invalid JSON"},
  };
  for (const auto& k : cases) {
    INFO("body " << json(k.body).dump(-1, ' ', true, json::error_handler_t::replace));
    require_problem(c.Post("/v1/fits", k.body, "application/json"), 400, k.word);
  }
  REQUIRE(f.job_entries().empty());
  // Trailing white space is fine.
  post_id(c.Post("/v1/fits", good + " \r\n\t\n", "application/json"));
}

TEST_CASE("store: GET /v1/fits pages past 1,000 jobs with ?after= and a next link",
          "[hostile][store]") {
  StoreFixture f({"--workers", "0", "--queue-size", "2000", "--http-threads", "4"});
  constexpr int kJobs = 1010;
  std::set<std::string> created;
  {
    // Two submitters: each POST waits for two fsyncs. Each keeps one connection alive: a new
    // connection per POST left 1,010 client ports in TIME_WAIT, and beside the other hostile
    // tests of a parallel ctest run the ephemeral ports ran out (every connect failed at once).
    struct Part {
      std::vector<std::string> ids;
      std::string first_failure;
    };
    std::vector<std::future<Part>> parts;
    for (int t = 0; t < 2; ++t) {
      parts.push_back(std::async(std::launch::async, [&f, t] {
        Part part;
        auto c = f.client();
        c.set_keep_alive(true);
        c.set_tcp_nodelay(true);  // the head and the body are two writes: no Nagle wait between them
        for (int k = t; k < kJobs; k += 2) {
          const auto res = c.Post(("/v1/fits?name=page-" + std::to_string(k)).c_str(), kTinyCsv, "text/csv");
          if (res && (res->status == 202 || res->status == 200)) {
            part.ids.push_back(json::parse(res->body).at("id"));
          } else if (part.first_failure.empty()) {
            part.first_failure = "POST " + std::to_string(k) + ": " +
                                 (res ? "status " + std::to_string(res->status) + ", " + res->body.substr(0, 300)
                                      : "no response, " + httplib::to_string(res.error()));
          }
        }
        return part;
      }));
    }
    std::string failures;
    for (auto& p : parts) {
      Part part = p.get();
      for (auto& id : part.ids) created.insert(id);
      if (!part.first_failure.empty()) failures += part.first_failure + "; ";
    }
    INFO("first failures: " << failures);
    REQUIRE(created.size() == kJobs);
  }
  auto c = f.client();
  // The newest-first order of the whole list, page by page.
  std::vector<std::string> seen;
  std::vector<std::string> created_at;
  std::string next = "/v1/fits?limit=1000";
  int pages = 0;
  while (!next.empty()) {
    INFO("page " << pages << ": " << next);
    REQUIRE(pages < 10);
    const auto res = c.Get(next.c_str());
    REQUIRE(res);
    REQUIRE(res->status == 200);
    const json doc = json::parse(res->body);
    for (const auto& job : doc.at("fits")) {
      seen.push_back(job.at("id"));
      created_at.push_back(job.at("created_at"));
    }
    ++pages;
    if (doc.contains("links") && doc.at("links").contains("next")) {
      next = doc.at("links").at("next").get<std::string>();
      REQUIRE(doc.at("fits").size() == 1000);
      REQUIRE(next.find("after=" + seen.back()) != std::string::npos);
    } else {
      next.clear();
    }
  }
  REQUIRE(pages == 2);
  REQUIRE(seen.size() == kJobs);
  REQUIRE(std::set<std::string>(seen.begin(), seen.end()) == created);
  for (std::size_t i = 1; i < created_at.size(); ++i) REQUIRE(created_at[i - 1] >= created_at[i]);
  // Small pages with a status filter walk the same order; the limit and filter are kept.
  std::vector<std::string> small;
  next = "/v1/fits?limit=300&status=queued";
  while (!next.empty()) {
    const auto res = c.Get(next.c_str());
    REQUIRE(res);
    REQUIRE(res->status == 200);
    const json doc = json::parse(res->body);
    for (const auto& job : doc.at("fits")) small.push_back(job.at("id"));
    next = doc.contains("links") && doc["links"].contains("next") ? doc["links"]["next"].get<std::string>() : "";
    if (!next.empty()) {
      REQUIRE(next.find("limit=300") != std::string::npos);
      REQUIRE(next.find("status=queued") != std::string::npos);
    }
  }
  REQUIRE(small == seen);
  // A cursor that names no job is a 400 naming the parameter; a cursor job whose status
  // changed still marks its place.
  require_problem(c.Get("/v1/fits?after=0123456789abcdef"), 400, "'after'");
  require_problem(c.Get("/v1/fits?after=nothex"), 400, "'after'");
  const std::string cursor = seen[499];
  REQUIRE(c.Delete(("/v1/fits/" + cursor).c_str())->status == 200);  // queued: cancelled
  const auto from = c.Get(("/v1/fits?limit=5&after=" + cursor).c_str());
  REQUIRE(from);
  REQUIRE(from->status == 200);
  const json page = json::parse(from->body);
  REQUIRE(page.at("fits").size() == 5);
  REQUIRE(page.at("fits")[0].at("id") == seen[500]);
}
