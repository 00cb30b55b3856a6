// brdfmapd --store postgres: several replicas on one real PostgreSQL database (PostgresServer).
// What must hold whatever happens to a replica or to the database:
//  * every acknowledged upload (2xx) completes, exactly once: one job row and one result row
//    per acknowledged upload, none lost, none duplicated;
//  * a fit whose replica was killed (kill -9) mid-fit is finished by another replica after its
//    lease expired;
//  * any replica, also one started after the work was done, serves every job and result;
//  * while the database is down, replicas answer 503 (readiness, uploads as problem+json with
//    Retry-After) and stay up; they recover by themselves when it is back.
#include <libpq-fe.h>

#include <catch2/catch.hpp>
#include <httplib.h>
#include <nlohmann/json.hpp>

#include <atomic>
#include <cmath>
#include <fstream>
#include <map>
#include <regex>
#include <memory>
#include <set>
#include <sstream>
#include <thread>

#include "hostile/daemon_process.h"
#include "store/postgres_server.h"

namespace {

using brdfmap::testing::DaemonProcess;
using brdfmap::testing::PostgresServer;
using nlohmann::json;
using Clock = std::chrono::steady_clock;

// The cheapest fit the server tests use: a small CSV table, draft quality, 4x4 components.
const char* const kFitQuery = "/v1/fits?quality=draft&M=4&N=4&max_outer_iterations=2";

/// Rows of a query as text (column by column), run on a fresh connection.
std::vector<std::vector<std::string>> query(const std::string& conninfo, const std::string& sql) {
  PGconn* conn = PQconnectdb(conninfo.c_str());
  if (PQstatus(conn) != CONNECTION_OK) {
    const std::string message = PQerrorMessage(conn);
    PQfinish(conn);
    throw std::runtime_error("test query: cannot connect: " + message);
  }
  PGresult* res = PQexec(conn, sql.c_str());
  if (PQresultStatus(res) != PGRES_TUPLES_OK) {
    const std::string message = PQresultErrorMessage(res);
    PQclear(res);
    PQfinish(conn);
    throw std::runtime_error("test query '" + sql + "': " + message);
  }
  std::vector<std::vector<std::string>> rows;
  for (int r = 0; r < PQntuples(res); ++r) {
    std::vector<std::string> row;
    for (int c = 0; c < PQnfields(res); ++c) row.emplace_back(PQgetvalue(res, r, c));
    rows.push_back(row);
  }
  PQclear(res);
  PQfinish(conn);
  return rows;
}

long long count(const std::string& conninfo, const std::string& sql) {
  return std::stoll(query(conninfo, sql).at(0).at(0));
}

/// A problem document without the fields that differ from run to run: the request id (random hex)
/// and the instance (the path, which holds a random fit id); either can hold "5432" by chance.
/// What stays (type, title, status, detail) is what the server wrote about the failure. A body
/// that is not JSON is returned whole, so it is still searched.
std::string without_random_fields(const std::string& body) {
  json doc = json::parse(body, nullptr, /*allow_exceptions=*/false);
  if (!doc.is_object()) return body;
  doc.erase("request_id");
  doc.erase("instance");
  return doc.dump();
}

/// A replica: brdfmapd --store postgres as a child process, restartable under a new id.
class Replica {
 public:
  Replica(std::string name, std::string dir, std::string url_file, std::vector<std::string> extra)
      : name_(std::move(name)), dir_(std::move(dir)), url_file_(std::move(url_file)),
        extra_(std::move(extra)) {
    start();
  }
  void start() {
    ++generation_;
    id_ = name_ + "-" + std::to_string(generation_);
    std::vector<std::string> args = {"--store", "postgres", "--database-url-file", url_file_,
                                     "--replica-id", id_};
    args.insert(args.end(), extra_.begin(), extra_.end());
    process_ = std::make_unique<DaemonProcess>(dir_, args, dir_ + "/" + name_ + ".log");
  }
  void kill_hard() { process_->kill_now(); }
  /// SIGTERM and wait for the graceful stop; the wait status (0: exit status 0).
  int terminate() { return process_->stop(); }
  bool alive() { return process_->alive(); }
  int port() const { return process_->port(); }
  const std::string& id() const { return id_; }
  std::string log() const { return process_->read_log(); }

 private:
  std::string name_, dir_, url_file_, id_;
  std::vector<std::string> extra_;
  int generation_ = 0;
  std::unique_ptr<DaemonProcess> process_;
};

httplib::Result http_get(int port, const std::string& path) {
  httplib::Client c("127.0.0.1", port);
  c.set_connection_timeout(3);
  c.set_read_timeout(15);
  return c.Get(path.c_str());
}

httplib::Result http_post(int port, const std::string& body, const std::string& key) {
  httplib::Client c("127.0.0.1", port);
  c.set_connection_timeout(3);
  c.set_read_timeout(15);
  httplib::Headers headers = {{"Idempotency-Key", key}};
  return c.Post(kFitQuery, headers, body, "text/csv");
}

/// A folder with the database URL file, and the database itself.
struct Setup {
  PostgresServer server;
  std::string dir = brdfmap::testing::make_temp_dir("brdfmap-replicas").string();
  std::string url_file = dir + "/database-url";
  std::string conninfo;
  Setup() {
    server.create_database("brdfmap");
    conninfo = server.conninfo("brdfmap");
    std::ofstream(url_file) << conninfo << "\n";
  }
  ~Setup() {
    std::error_code ignored;
    std::filesystem::remove_all(dir, ignored);
  }
};

/// Waits until no job is queued or running (true) or `limit` passed (false).
bool wait_all_finished(const std::string& conninfo, std::chrono::seconds limit) {
  const auto deadline = Clock::now() + limit;
  while (Clock::now() < deadline) {
    try {
      if (count(conninfo, "SELECT count(*) FROM jobs WHERE status IN ('queued', 'running')") == 0) {
        return true;
      }
    } catch (const std::runtime_error&) {
      // the database restarting: ask again
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(200));
  }
  return false;
}

/// Every acknowledged job succeeded with exactly one result row, and the database holds no
/// other job.
void require_exactly_once(const std::string& conninfo, const std::set<std::string>& accepted) {
  const auto jobs = query(conninfo, "SELECT id, status FROM jobs ORDER BY id");
  std::set<std::string> stored;
  for (const auto& row : jobs) {
    INFO("job " << row[0]);
    CHECK(row[1] == "succeeded");
    stored.insert(row[0]);
  }
  CHECK(stored == accepted);
  CHECK(count(conninfo, "SELECT count(*) FROM job_results") == static_cast<long long>(accepted.size()));
  CHECK(count(conninfo, "SELECT count(*) FROM (SELECT job_id FROM job_results GROUP BY job_id "
                        "HAVING count(*) > 1) d") == 0);
  CHECK(count(conninfo, "SELECT count(*) FROM jobs j LEFT JOIN job_results r ON r.job_id = j.id "
                        "WHERE r.job_id IS NULL OR r.status <> 'succeeded' OR r.document IS NULL") == 0);
}

const std::vector<std::string> kReplicaArgs = {"--workers", "1", "--lease-seconds", "2",
                                               "--poll-interval-ms", "100", "--queue-size", "1000",
                                               "--log-level", "warn"};

/// One statement that returns no rows, on a fresh connection.
void execute(const std::string& conninfo, const std::string& sql) {
  PGconn* conn = PQconnectdb(conninfo.c_str());
  PGresult* res = PQexec(conn, sql.c_str());
  const bool ok = PQresultStatus(res) == PGRES_COMMAND_OK;
  const std::string message = PQresultErrorMessage(res);
  PQclear(res);
  PQfinish(conn);
  if (!ok) throw std::runtime_error("test statement '" + sql + "': " + message);
}

/// small_csv_table's material on a finer grid: 6 x 16 x 16 x 48 = 73,728 samples, 4.5 MiB in
/// memory (64 bytes a sample), past the 4 MiB from which the plot view is kept and stored.
std::string large_csv_table() {
  std::ostringstream out;
  out << "theta_i,phi_i,theta_o,phi_o,r,g,b\n";
  const double pi = 3.14159265358979323846;
  for (int ti = 0; ti <= 75; ti += 15) {
    for (int k = 0; k < 16; ++k) {
      const double pi_deg = 22.5 * k;
      for (int to = 0; to <= 75; to += 5) {
        for (int m = 0; m < 48; ++m) {
          const double po_deg = 7.5 * m;
          const double a = ti * pi / 180, b = pi_deg * pi / 180, c = to * pi / 180, d = po_deg * pi / 180;
          const double hx = std::sin(a) * std::cos(b) + std::sin(c) * std::cos(d);
          const double hy = std::sin(a) * std::sin(b) + std::sin(c) * std::sin(d);
          const double hz = std::cos(a) + std::cos(c);
          const double theta_h = std::atan2(std::sqrt(hx * hx + hy * hy), hz);
          const double w = 12.0 * pi / 180;
          const double v = 0.2 / pi + 4.0 * std::exp(-theta_h * theta_h / (2 * w * w));
          out << ti << ',' << pi_deg << ',' << to << ',' << po_deg << ',' << v << ',' << v << ',' << v << '\n';
        }
      }
    }
  }
  return out.str();
}

/// `count` replicas r0, r1, ... on the setup's database, with kReplicaArgs.
std::vector<std::unique_ptr<Replica>> start_replicas(const Setup& setup, int count) {
  std::vector<std::unique_ptr<Replica>> replicas;
  for (int r = 0; r < count; ++r) {
    replicas.push_back(std::make_unique<Replica>("r" + std::to_string(r), setup.dir, setup.url_file, kReplicaArgs));
  }
  return replicas;
}

}  // namespace

TEST_CASE("replicas: 200 uploads over three replicas, 20 of them killed mid-fit, each job done once",
          "[store][replicas]") {
  Setup setup;
  std::vector<std::unique_ptr<Replica>> replicas = start_replicas(setup, 3);
  const std::vector<std::string> tables = {brdfmap::testing::small_csv_table(0.2, 4.0, 12.0),
                                           brdfmap::testing::small_csv_table(0.05, 10.0, 8.0),
                                           brdfmap::testing::small_csv_table(0.4, 1.0, 20.0)};
  std::set<std::string> accepted;
  // A job running when its replica died -> the replicas that died running it (a retaken job
  // can be running on the next victim too).
  std::map<std::string, std::vector<std::string>> killed_job_owners;
  constexpr int kUploads = 200;
  constexpr int kKills = 20;
  int kills = 0;

  int uploads = 0;
  // Posts the next upload to replica `r`; with the same Idempotency-Key to the next replica if
  // it does not answer, so that a retry can never make a second job.
  auto upload_next = [&](std::size_t r) {
    const int k = uploads++;
    const std::string key = "upload-" + std::to_string(k);
    const std::string& table = tables[static_cast<std::size_t>(k) % tables.size()];
    bool acknowledged = false;
    for (std::size_t attempt = 0; attempt < 6 && !acknowledged; ++attempt) {
      Replica& target = *replicas[(r + attempt) % replicas.size()];
      const auto res = http_post(target.port(), table, key);
      if (res && (res->status == 202 || res->status == 200)) {
        accepted.insert(json::parse(res->body).at("id").get<std::string>());
        acknowledged = true;
      }
    }
    REQUIRE(acknowledged);
  };

  // Kills replica `r` while it runs a fit (the lease table says so), then restarts it. While
  // it runs none, the next upload goes to it (it wakes its own worker for it).
  auto kill_mid_fit = [&](std::size_t r) -> bool {
    Replica& victim = *replicas[r];
    const auto deadline = Clock::now() + std::chrono::seconds(30);
    auto next_post = Clock::now();
    std::vector<std::vector<std::string>> running;
    while (Clock::now() < deadline) {
      running = query(setup.conninfo, "SELECT id FROM jobs WHERE status = 'running' AND lease_owner = '" +
                                          victim.id() + "' AND lease_expires_at > now()");
      if (!running.empty()) break;
      if (uploads < kUploads && Clock::now() >= next_post) {
        upload_next(r);
        next_post = Clock::now() + std::chrono::milliseconds(200);
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
    REQUIRE_FALSE(running.empty());  // a fit was in progress on it
    victim.kill_hard();
    const std::string id = running[0][0];
    const std::string dead = victim.id();
    victim.start();
    // Mid-fit only if the fit had not written its result in the instant before the kill.
    if (count(setup.conninfo, "SELECT count(*) FROM job_results WHERE job_id = '" + id +
                                  "' AND written_by = '" + dead + "'") == 0) {
      killed_job_owners[id].push_back(dead);
      ++kills;
      return true;
    }
    return false;
  };

  // Round-robin uploads; a kill after every 8th, rotating over the replicas, until 20.
  while (uploads < kUploads) {
    upload_next(static_cast<std::size_t>(uploads) % replicas.size());
    if (uploads % 8 == 0 && kills < kKills) {
      for (int tries = 0; tries < 5; ++tries) {
        if (kill_mid_fit(static_cast<std::size_t>(kills) % replicas.size())) break;
      }
    }
  }
  REQUIRE(kills == kKills);
  REQUIRE(accepted.size() == kUploads);

  INFO("replica log r0:\n" << replicas[0]->log().substr(0, 3000));
  REQUIRE(wait_all_finished(setup.conninfo, std::chrono::seconds(150)));
  require_exactly_once(setup.conninfo, accepted);

  // Each fit whose replica died was finished by another one, in a later attempt.
  std::size_t kills_seen = 0;
  for (const auto& [id, dead] : killed_job_owners) {
    kills_seen += dead.size();
    INFO("job " << id << " was running on " << dead.size() << " replicas when they were killed");
    const auto row = query(setup.conninfo,
                           "SELECT r.written_by, j.attempts FROM job_results r JOIN jobs j ON "
                           "j.id = r.job_id WHERE r.job_id = '" + id + "'");
    REQUIRE(row.size() == 1);
    for (const std::string& replica : dead) CHECK(row[0][0] != replica);
    CHECK(std::stoi(row[0][1]) >= static_cast<int>(dead.size()) + 1);
  }
  CHECK(kills_seen == static_cast<std::size_t>(kKills));

  // A replica started now (running no fits) serves every job with its result.
  Replica late("late", setup.dir, setup.url_file, {"--workers", "0", "--log-level", "warn"});
  int served = 0;
  for (const std::string& id : accepted) {
    const auto res = http_get(late.port(), "/v1/fits/" + id);
    REQUIRE(res);
    INFO("GET /v1/fits/" << id << ": " << res->status << " " << res->body.substr(0, 300)
                          << "\nlate replica's log:\n" << late.log().substr(0, 3000));
    REQUIRE(res->status == 200);
    const json doc = json::parse(res->body);
    CHECK(doc.at("status") == "succeeded");
    CHECK(doc.at("result").at("parameters").is_object());
    ++served;
  }
  CHECK(served == kUploads);
  const auto model = http_get(late.port(), "/v1/fits/" + *accepted.begin() + "/model");
  REQUIRE(model);
  CHECK(model->status == 200);
  for (auto& replica : replicas) CHECK(replica->alive());
  // A clean stop after all that (in a sanitizer build: no report either).
  for (auto& replica : replicas) CHECK(replica->terminate() == 0);
  CHECK(late.terminate() == 0);
}

TEST_CASE("replicas: the database stopped and restarted under load: 503 while down, nothing lost",
          "[store][replicas]") {
  Setup setup;
  std::vector<std::unique_ptr<Replica>> replicas = start_replicas(setup, 3);
  const std::string table = brdfmap::testing::small_csv_table();

  // A client posting all along: before, during and after the outage. As a client should, it
  // sends a refused upload again with the same Idempotency-Key until it is acknowledged: an
  // upload whose commit reached the database but whose answer was lost with the connection
  // (refused with 503) is then acknowledged as the same job, never stored twice.
  std::mutex mutex;
  std::set<std::string> accepted;
  std::atomic<int> refused_503{0}, other{0};
  std::atomic<bool> done{false};
  std::thread client([&] {
    int k = 0;
    bool retry = false;
    for (int attempt = 0; !done || retry; ++attempt) {
      if (!retry) ++k;
      const auto res = http_post(replicas[static_cast<std::size_t>(attempt) % 3]->port(), table,
                                 "load-" + std::to_string(k));
      retry = false;
      if (res && (res->status == 202 || res->status == 200)) {
        std::lock_guard<std::mutex> lock(mutex);
        accepted.insert(json::parse(res->body).at("id").get<std::string>());
      } else if (res && res->status == 503) {
        ++refused_503;
        retry = true;
      } else {
        ++other;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
  });
  auto accepted_count = [&] {
    std::lock_guard<std::mutex> lock(mutex);
    return accepted.size();
  };
  while (accepted_count() < 20) std::this_thread::sleep_for(std::chrono::milliseconds(20));

  setup.server.stop();
  // Down for longer than a lease: fits that end meanwhile keep their results until it is back.
  const auto down_until = Clock::now() + std::chrono::seconds(4);
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  for (auto& replica : replicas) {
    const auto ready = http_get(replica->port(), "/readyz");
    REQUIRE(ready);
    CHECK(ready->status == 503);
    const auto post = http_post(replica->port(), table, "during-outage");
    REQUIRE(post);
    CHECK(post->status == 503);
    CHECK(post->get_header_value("Content-Type") == "application/problem+json");
    CHECK_FALSE(post->get_header_value("Retry-After").empty());
    CHECK(json::parse(post->body).at("status") == 503);
    const auto list = http_get(replica->port(), "/v1/fits");
    REQUIRE(list);
    CHECK(list->status == 503);
  }
  const std::size_t before_restart = accepted_count();
  std::this_thread::sleep_until(down_until);
  CHECK(accepted_count() == before_restart);  // nothing is acknowledged while it is down
  setup.server.start();

  // Every replica recovers by itself.
  for (auto& replica : replicas) {
    const auto deadline = Clock::now() + std::chrono::seconds(20);
    int status = 0;
    while (Clock::now() < deadline) {
      const auto ready = http_get(replica->port(), "/readyz");
      status = ready ? ready->status : 0;
      if (status == 200) break;
      std::this_thread::sleep_for(std::chrono::milliseconds(100));
    }
    CHECK(status == 200);
  }
  const std::size_t after_restart = accepted_count();
  while (accepted_count() < after_restart + 10) std::this_thread::sleep_for(std::chrono::milliseconds(20));
  done = true;
  client.join();

  CHECK(refused_503 > 0);
  CHECK(other == 0);
  REQUIRE(wait_all_finished(setup.conninfo, std::chrono::seconds(120)));
  require_exactly_once(setup.conninfo, accepted);
  for (auto& replica : replicas) {
    INFO(replica->id() << " log:\n" << replica->log().substr(0, 2000));
    CHECK(replica->alive());
    CHECK(replica->terminate() == 0);
  }
}

TEST_CASE("replicas: the 503 check drops only the random fields", "[store][replicas]") {
  // The check can still fail: a detail that names the port or the socket folder stays in.
  const std::string leaky =
      json{{"type", "/problems/database-unavailable"}, {"status", 503},
           {"detail", "could not connect to host=/tmp/pg port=5432"},
           {"instance", "/v1/fits/ab5432cd"}, {"request_id", "0054320000000000"}}
          .dump();
  CHECK(without_random_fields(leaky).find("5432") != std::string::npos);
  CHECK(without_random_fields(leaky).find("/tmp/pg") != std::string::npos);
  // Random digits in the request id or the path alone do not.
  const std::string clean =
      json{{"type", "/problems/database-unavailable"}, {"status", 503},
           {"detail", "the job store is not answering"},
           {"instance", "/v1/fits/ab5432cd"}, {"request_id", "0054320000000000"}}
          .dump();
  CHECK(without_random_fields(clean).find("5432") == std::string::npos);
  CHECK(without_random_fields("not json 5432").find("5432") != std::string::npos);
}

TEST_CASE("replicas: a frozen database: every request answered within 2 s, /livez at once, "
          "503 naming no address", "[store][replicas]") {
  Setup setup;
  Replica replica("f0", setup.dir, setup.url_file,
                  {"--workers", "0", "--queue-size", "1000", "--log-level", "warn"});
  const auto posted = http_post(replica.port(), brdfmap::testing::small_csv_table(), "frozen-1");
  REQUIRE(posted);
  REQUIRE(posted->status == 202);
  const std::string id = json::parse(posted->body).at("id").get<std::string>();

  setup.server.freeze();  // SIGSTOP: connections stay open, nothing answers
  std::atomic<bool> probing{true};
  std::atomic<double> worst_livez{0.0};
  std::atomic<int> livez_failed{0};
  std::thread livez([&] {
    while (probing) {
      const auto t0 = Clock::now();
      const auto r = http_get(replica.port(), "/livez");
      const double s = std::chrono::duration<double>(Clock::now() - t0).count();
      if (!r || r->status != 200) ++livez_failed;
      if (s > worst_livez) worst_livez = s;
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
  });
  // 70 database-bound requests at once (more than the connection threads).
  const std::vector<std::string> paths = {"/v1/fits/" + id, "/v1/fits", "/readyz",
                                          "/v1/fits/" + id + "/table"};
  std::vector<std::thread> clients;
  std::mutex mutex;
  std::vector<double> seconds;
  std::vector<int> statuses;
  std::vector<std::string> bodies;
  for (int i = 0; i < 70; ++i) {
    clients.emplace_back([&, i] {
      const auto t0 = Clock::now();
      const auto r = http_get(replica.port(), paths[static_cast<std::size_t>(i) % paths.size()]);
      const double s = std::chrono::duration<double>(Clock::now() - t0).count();
      std::lock_guard<std::mutex> lock(mutex);
      seconds.push_back(s);
      statuses.push_back(r ? r->status : 0);
      bodies.push_back(r ? r->body : "");
    });
  }
  for (auto& c : clients) c.join();
  std::this_thread::sleep_for(std::chrono::seconds(2));  // /livez keeps being asked
  probing = false;
  livez.join();
  setup.server.thaw();

  for (std::size_t i = 0; i < seconds.size(); ++i) {
    INFO("request " << i << ": " << statuses[i] << " after " << seconds[i] << " s: " << bodies[i]);
    CHECK((statuses[i] == 503 || statuses[i] == 200 || statuses[i] == 409));
    CHECK(seconds[i] < 2.0);
    if (statuses[i] == 503) {
      // No internal address: neither the socket folder nor the port. Searched without the
      // request id and the path, whose random hex can hold "5432".
      const std::string fixed = without_random_fields(bodies[i]);
      CHECK(fixed.find("5432") == std::string::npos);
      CHECK(fixed.find(setup.server.conninfo().substr(5, 20)) == std::string::npos);
    }
  }
  INFO("slowest /livez " << worst_livez << " s");
  CHECK(livez_failed == 0);
  // At once: the requests beyond the waiting bound are answered 503 at once, so a thread is free
  // (without the bound, /livez waited for the 1 s request timeout, 0.95 s).
  CHECK(worst_livez < 0.5);
  // Back by itself once the database answers.
  const auto deadline = Clock::now() + std::chrono::seconds(20);
  int status = 0;
  while (Clock::now() < deadline && status != 200) {
    const auto r = http_get(replica.port(), "/v1/fits/" + id);
    status = r ? r->status : 0;
    if (status != 200) std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  CHECK(status == 200);
  CHECK(replica.terminate() == 0);
}

TEST_CASE("replicas: the plots of a large table come from the plot view stored with its result, "
          "on any replica, without the upload", "[store][replicas]") {
  Setup setup;
  Replica worker("pv-worker", setup.dir, setup.url_file, kReplicaArgs);
  Replica front("pv-front", setup.dir, setup.url_file, {"--workers", "0", "--log-level", "warn"});
  const std::string table = large_csv_table();
  std::vector<std::string> ids;
  for (int i = 0; i < 2; ++i) {
    const auto posted = http_post(front.port(), table, "plot-view-" + std::to_string(i));
    REQUIRE(posted);
    REQUIRE(posted->status == 202);
    ids.push_back(json::parse(posted->body).at("id").get<std::string>());
  }
  REQUIRE(wait_all_finished(setup.conninfo, std::chrono::seconds(300)));
  for (const auto& id : ids) {
    INFO("fit " << id);
    REQUIRE(count(setup.conninfo, "SELECT count(*) FROM jobs WHERE id = '" + id + "' AND status = 'succeeded'") == 1);
    // Written with the result by the replica that ran the fit.
    CHECK(count(setup.conninfo, "SELECT count(*) FROM job_plot_views WHERE job_id = '" + id + "'") == 1);
  }
  const std::string path = "/v1/fits/" + ids[0] + "/plots/slices.png?size=96";
  // Drawn by the worker from the view it made while it held the table.
  const auto drawn = http_get(worker.port(), path);
  REQUIRE(drawn);
  REQUIRE(drawn->status == 200);
  // Without the upload, another replica can draw the plots only from the stored view (parsing
  // the upload would answer 404): the same bytes.
  execute(setup.conninfo, "DELETE FROM job_uploads WHERE job_id = '" + ids[0] + "'");
  const auto other = http_get(front.port(), path);
  REQUIRE(other);
  INFO(other->body.substr(0, 300));
  CHECK(other->status == 200);
  CHECK(other->body == drawn->body);
  const auto distribution = http_get(front.port(), "/v1/fits/" + ids[0] + "/plots/distribution.png?size=96");
  REQUIRE(distribution);
  CHECK(distribution->status == 200);

  // A fit stored without a view (an older build): its first plot parses the upload and stores
  // the view, which a replica started afterwards reads.
  execute(setup.conninfo, "DELETE FROM job_plot_views WHERE job_id = '" + ids[1] + "'");
  const std::string second = "/v1/fits/" + ids[1] + "/plots/slices.png?size=96";
  const auto parsed = http_get(front.port(), second);
  REQUIRE(parsed);
  REQUIRE(parsed->status == 200);
  CHECK(count(setup.conninfo, "SELECT count(*) FROM job_plot_views WHERE job_id = '" + ids[1] + "'") == 1);
  execute(setup.conninfo, "DELETE FROM job_uploads WHERE job_id = '" + ids[1] + "'");
  Replica late("pv-late", setup.dir, setup.url_file, {"--workers", "0", "--log-level", "warn"});
  const auto stored = http_get(late.port(), second);
  REQUIRE(stored);
  CHECK(stored->status == 200);
  CHECK(stored->body == parsed->body);

  // Deleted with the job.
  httplib::Client c("127.0.0.1", front.port());
  const auto deleted = c.Delete(("/v1/fits/" + ids[0]).c_str());
  REQUIRE(deleted);
  CHECK(deleted->status == 204);
  CHECK(count(setup.conninfo, "SELECT count(*) FROM job_plot_views WHERE job_id = '" + ids[0] + "'") == 0);
  CHECK(late.terminate() == 0);
  CHECK(front.terminate() == 0);
  CHECK(worker.terminate() == 0);
}

TEST_CASE("replicas: a DELETE through one replica cancels the fit another one runs, SIGTERM gives "
          "a running fit back", "[store][replicas]") {
  Setup setup;
  Replica worker("worker", setup.dir, setup.url_file, kReplicaArgs);
  Replica front("front", setup.dir, setup.url_file, {"--workers", "0", "--log-level", "warn"});
  // A fit of a few seconds (the read-only disk test's), so that it is still running when the
  // DELETE arrives and when the replica is stopped.
  const std::string slow_query = "/v1/fits?quality=standard&max_outer_iterations=40&tolerance=1e-12";
  auto post_slow = [&](int port) {
    httplib::Client c("127.0.0.1", port);
    c.set_read_timeout(15);
    const auto res = c.Post(slow_query.c_str(), brdfmap::testing::small_csv_table(), "text/csv");
    REQUIRE(res);
    REQUIRE(res->status == 202);
    return json::parse(res->body).at("id").get<std::string>();
  };
  auto wait_running_on = [&](const std::string& id, const std::string& replica) {
    const auto deadline = Clock::now() + std::chrono::seconds(20);
    while (count(setup.conninfo, "SELECT count(*) FROM jobs WHERE id = '" + id +
                                     "' AND status = 'running' AND lease_owner = '" + replica + "'") == 0) {
      REQUIRE(Clock::now() < deadline);
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
  };

  const std::string id = post_slow(front.port());
  wait_running_on(id, worker.id());
  {
    httplib::Client c("127.0.0.1", front.port());
    const auto res = c.Delete(("/v1/fits/" + id).c_str());
    REQUIRE(res);
    CHECK(res->status == 200);
    CHECK(json::parse(res->body).at("status") == "cancelled");
  }
  // The worker stops at its next lease renewal (lease/3) and writes the cancellation.
  const auto deadline = Clock::now() + std::chrono::seconds(10);
  std::vector<std::vector<std::string>> row;
  while (Clock::now() < deadline) {
    row = query(setup.conninfo, "SELECT j.status, r.status, r.written_by FROM jobs j JOIN "
                                "job_results r ON r.job_id = j.id WHERE j.id = '" + id + "'");
    if (!row.empty()) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  REQUIRE(row.size() == 1);
  CHECK(row[0][0] == "cancelled");
  CHECK(row[0][1] == "cancelled");
  CHECK(row[0][2] == worker.id());
  const auto got = http_get(front.port(), "/v1/fits/" + id);
  REQUIRE(got);
  CHECK(json::parse(got->body).at("status") == "cancelled");

  // SIGTERM while a fit runs: the job is queued again at once (no lease to wait for).
  const std::string second = post_slow(front.port());
  wait_running_on(second, worker.id());
  CHECK(worker.terminate() == 0);
  const auto after = query(setup.conninfo, "SELECT status, coalesce(lease_owner, '') FROM jobs "
                                           "WHERE id = '" + second + "'");
  REQUIRE(after.size() == 1);
  CHECK(after[0][0] == "queued");
  CHECK(after[0][1].empty());
  CHECK(count(setup.conninfo, "SELECT count(*) FROM job_results WHERE job_id = '" + second + "'") == 0);
}

TEST_CASE("replicas: --queue-size bounds the jobs queued in the whole database", "[store][replicas]") {
  Setup setup;
  Replica a("q0", setup.dir, setup.url_file, {"--workers", "0", "--queue-size", "2", "--log-level", "warn"});
  Replica b("q1", setup.dir, setup.url_file, {"--workers", "0", "--queue-size", "2", "--log-level", "warn"});
  const std::string table = brdfmap::testing::small_csv_table();
  std::vector<std::string> ids;
  for (const char* key : {"queue-1", "queue-2"}) {
    const auto res = http_post(a.port(), table, key);
    REQUIRE(res);
    REQUIRE(res->status == 202);
    ids.push_back(json::parse(res->body).at("id").get<std::string>());
  }
  // Two queued through the first replica fill the queue for the second one too.
  const auto full = http_post(b.port(), table, "queue-3");
  REQUIRE(full);
  INFO(full->body);
  CHECK(full->status == 503);
  CHECK(full->get_header_value("Retry-After") == "5");
  CHECK(json::parse(full->body).at("type").get<std::string>().find("queue-full") != std::string::npos);
  // A cancelled job is no longer queued: the next upload fits.
  httplib::Client c("127.0.0.1", b.port());
  const auto cancelled = c.Delete(("/v1/fits/" + ids[0]).c_str());
  REQUIRE(cancelled);
  CHECK(cancelled->status == 200);
  const auto again = http_post(b.port(), table, "queue-3");
  REQUIRE(again);
  CHECK(again->status == 202);
  CHECK(a.terminate() == 0);
  CHECK(b.terminate() == 0);
}

TEST_CASE("replicas: Server-Timing tells a status read's database time apart from its handler's",
          "[store][replicas]") {
  Setup setup;
  Replica a("t0", setup.dir, setup.url_file, {"--workers", "0", "--log-level", "warn"});
  const auto posted = http_post(a.port(), brdfmap::testing::small_csv_table(), "timing-1");
  REQUIRE(posted);
  REQUIRE(posted->status == 202);
  const std::string id = json::parse(posted->body).at("id").get<std::string>();
  httplib::Client c("127.0.0.1", a.port());
  const auto status = c.Get(("/v1/fits/" + id).c_str());
  REQUIRE(status);
  REQUIRE(status->status == 200);
  const std::string timing = status->get_header_value("Server-Timing");
  INFO(timing);
  std::smatch m;
  REQUIRE(std::regex_match(timing, m, std::regex(R"(app;dur=([0-9]+\.[0-9]{3}), db;dur=([0-9]+\.[0-9]{3}))")));
  const double app = std::stod(m[1].str()), db = std::stod(m[2].str());
  CHECK(db > 0.0);  // one statement on the database at least
  CHECK(db <= app);
  // A request that asks nothing of the database says so by leaving `db` out.
  const auto live = c.Get("/livez");
  REQUIRE(live);
  CHECK(std::regex_match(live->get_header_value("Server-Timing"), std::regex(R"(app;dur=[0-9]+\.[0-9]{3})")));
  CHECK(a.terminate() == 0);
}

TEST_CASE("replicas: a finished job read through one replica and deleted through another is gone "
          "from both at once", "[store][replicas]") {
  Setup setup;
  Replica a("d0", setup.dir, setup.url_file, {"--workers", "1", "--poll-interval-ms", "100", "--log-level", "warn"});
  Replica b("d1", setup.dir, setup.url_file, {"--workers", "0", "--log-level", "warn"});
  const auto posted = http_post(a.port(), brdfmap::testing::small_csv_table(), "kept-1");
  REQUIRE(posted);
  REQUIRE(posted->status == 202);
  const std::string id = json::parse(posted->body).at("id").get<std::string>();
  REQUIRE(wait_all_finished(setup.conninfo, std::chrono::seconds(60)));
  const std::string path = "/v1/fits/" + id;
  // Read twice through b: the second answer comes from what b kept of the finished job (a key
  // lookup on the database), and must be the same document, result included.
  const auto first = http_get(b.port(), path);
  REQUIRE(first);
  REQUIRE(first->status == 200);
  REQUIRE(json::parse(first->body).at("status") == "succeeded");
  REQUIRE(json::parse(first->body).contains("result"));
  const auto second = http_get(b.port(), path);
  REQUIRE(second);
  CHECK(second->status == 200);
  CHECK(second->body == first->body);
  CHECK(second->body == http_get(a.port(), path)->body);
  // Deleted through a: b answers 404 at once.
  httplib::Client c("127.0.0.1", a.port());
  const auto removed = c.Delete(path.c_str());
  REQUIRE(removed);
  REQUIRE(removed->status == 204);
  const auto gone = http_get(b.port(), path);
  REQUIRE(gone);
  CHECK(gone->status == 404);
  const auto gone_again = http_get(b.port(), path);
  REQUIRE(gone_again);
  CHECK(gone_again->status == 404);
  CHECK(a.terminate() == 0);
  CHECK(b.terminate() == 0);
}
