// Faults (issue 7): brdfmapd killed with SIGKILL at random points during 100 small fits, and a
// data directory on a full disk. Nothing acknowledged may be lost, duplicated or half-written.
#include <sys/mount.h>

#include <catch2/catch.hpp>
#include <httplib.h>
#include <nlohmann/json.hpp>

#include <future>
#include <optional>
#include <set>

#include "hostile/daemon_process.h"

namespace {

using brdfmap::testing::DaemonProcess;
using brdfmap::testing::make_temp_dir;
using nlohmann::json;

std::string slurp(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

/// Every job.json and result.json under DATA_DIR/jobs parses as JSON; returns how many
/// result files there are. Fails the test naming the first broken file.
int require_store_parses(const std::filesystem::path& data_dir) {
  int results = 0;
  for (const auto& entry : std::filesystem::recursive_directory_iterator(data_dir / "jobs")) {
    const std::string name = entry.path().filename().string();
    if (name != "job.json" && name != "result.json") continue;
    INFO("file " << entry.path());
    const std::string text = slurp(entry.path());
    REQUIRE_NOTHROW(json::parse(text));
    if (name == "result.json") ++results;
  }
  return results;
}

/// The fields of a fit.json that must be the same for every run of the same fit.
json fit_signature(const json& result) {
  return json{{"parameters", result.at("parameters")}};
}

/// Queries and posts against a daemon whose port changes at every restart.
struct Client {
  int port = 0;
  httplib::Result get(const std::string& path) {
    httplib::Client c("127.0.0.1", port);
    c.set_connection_timeout(5);
    c.set_read_timeout(10);
    return c.Get(path.c_str());
  }
  httplib::Result post(const std::string& path, const std::string& body) {
    httplib::Client c("127.0.0.1", port);
    c.set_connection_timeout(5);
    c.set_read_timeout(10);
    return c.Post(path.c_str(), body, "text/csv");
  }
};

const char* const kFitQuery = "?quality=draft&M=4&N=4&max_outer_iterations=2";

}  // namespace

TEST_CASE("faults: kill -9 at random points during 100 fits loses and duplicates nothing",
          "[faults]") {
  const auto dir = make_temp_dir("brdfmap-kill9");
  const auto data_dir = dir / "data";
  const std::vector<std::string> args = {"--workers", "2", "--queue-size", "200"};
  const std::vector<std::string> tables = {brdfmap::testing::small_csv_table(0.2, 4.0, 12.0),
                                           brdfmap::testing::small_csv_table(0.05, 10.0, 8.0),
                                           brdfmap::testing::small_csv_table(0.4, 1.0, 20.0)};
  auto daemon = std::make_unique<DaemonProcess>(data_dir.string(), args, (dir / "daemon.log").string());
  Client client{daemon->port()};

  // Reference results, each from one uninterrupted run.
  std::vector<json> reference;
  for (std::size_t t = 0; t < tables.size(); ++t) {
    httplib::Client c("127.0.0.1", client.port);
    c.set_read_timeout(120);
    httplib::Headers wait = {{"Prefer", "wait=60"}};
    const auto res = c.Post((std::string("/v1/fits") + kFitQuery + "&name=reference-" + std::to_string(t)).c_str(),
                            wait, tables[t], "text/csv");
    REQUIRE(res);
    INFO(res->body.substr(0, 400));
    REQUIRE(res->status == 200);
    const json doc = json::parse(res->body);
    REQUIRE(doc.at("status") == "succeeded");
    reference.push_back(fit_signature(doc.at("result")));
  }

  std::mt19937 rng(20260115);
  std::map<std::string, std::size_t> accepted;  // id -> table index
  std::map<std::string, std::string> accepted_name;
  int kills = 0, refused = 0;
  auto restart = [&] {
    daemon->kill_now();
    ++kills;
    daemon = std::make_unique<DaemonProcess>(data_dir.string(), args, (dir / "daemon.log").string());
    client.port = daemon->port();
  };
  constexpr int kSubmissions = 100;
  for (int k = 0; k < kSubmissions; ++k) {
    const std::size_t t = static_cast<std::size_t>(k) % tables.size();
    const std::string name = "job-" + std::to_string(k);
    const std::string path = std::string("/v1/fits") + kFitQuery + "&name=" + name;
    const int mode = std::uniform_int_distribution<int>(0, 9)(rng);
    if (mode < 3) {
      // Kill while the request is in flight, at a random moment between 0 and 20 ms.
      auto pending = std::async(std::launch::async, [&client, path, &tables, t] {
        Client c{client.port};
        return c.post(path, tables[t]);
      });
      std::this_thread::sleep_for(std::chrono::microseconds(std::uniform_int_distribution<int>(0, 20000)(rng)));
      daemon->kill_now();
      const auto res = pending.get();
      if (res && res->status == 202) {
        const json doc = json::parse(res->body);
        accepted[doc.at("id")] = t;
        accepted_name[doc.at("id")] = name;
      } else {
        ++refused;  // not acknowledged: the job may or may not exist, but at most once
      }
      ++kills;
      daemon = std::make_unique<DaemonProcess>(data_dir.string(), args, (dir / "daemon.log").string());
      client.port = daemon->port();
      continue;
    }
    const auto res = client.post(path, tables[t]);
    REQUIRE(res);
    INFO(res->body.substr(0, 400));
    REQUIRE((res->status == 202 || res->status == 200));
    const json doc = json::parse(res->body);
    accepted[doc.at("id")] = t;
    accepted_name[doc.at("id")] = name;
    if (mode == 9) {
      // Kill while fits are running: a random moment in the next 0-400 ms.
      std::this_thread::sleep_for(std::chrono::milliseconds(std::uniform_int_distribution<int>(0, 400)(rng)));
      restart();
    }
  }

  // Let everything finish (bounded: the loop stops by itself).
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(300);
  json list;
  for (;;) {
    const auto res = client.get("/v1/fits?limit=1000");
    REQUIRE(res);
    REQUIRE(res->status == 200);
    list = json::parse(res->body);
    bool all_done = true;
    for (const auto& job : list.at("fits")) {
      const std::string s = job.at("status");
      if (s == "queued" || s == "running") all_done = false;
    }
    if (all_done) break;
    REQUIRE(std::chrono::steady_clock::now() < deadline);
    std::this_thread::sleep_for(std::chrono::milliseconds(250));
  }
  daemon->stop();
  daemon.reset();

  // No result file half-written; every job folder readable.
  const int result_files = require_store_parses(data_dir);

  // Restart once more and check every accepted job, by id and by name.
  daemon = std::make_unique<DaemonProcess>(data_dir.string(), args, (dir / "daemon.log").string());
  client.port = daemon->port();
  // Count submissions by name in the store itself (every job folder's job.json).
  std::map<std::string, int> name_count;
  for (const auto& entry : std::filesystem::directory_iterator(data_dir / "jobs")) {
    const auto record = entry.path() / "job.json";
    if (!std::filesystem::exists(record)) continue;
    ++name_count[json::parse(slurp(record)).at("source_name").get<std::string>()];
  }
  int reran = 0;
  for (const auto& [id, t] : accepted) {
    INFO("job " << id << " (" << accepted_name[id] << ")");
    const auto res = client.get("/v1/fits/" + id);
    REQUIRE(res);
    REQUIRE(res->status == 200);
    const json doc = json::parse(res->body);
    REQUIRE(doc.at("status") == "succeeded");
    REQUIRE(fit_signature(doc.at("result")) == reference[t]);
    REQUIRE(name_count[accepted_name[id]] == 1);  // never duplicated
    if (doc.at("attempts").get<int>() > 1) ++reran;
  }
  for (const auto& [name, count] : name_count) {
    INFO(name);
    REQUIRE(count == 1);  // not even an unacknowledged submission appears twice
  }
  const std::size_t lost = accepted.size() - [&] {
    std::size_t found = 0;
    for (const auto& [id, t] : accepted) found += client.get("/v1/fits/" + id)->status == 200;
    return found;
  }();
  REQUIRE(lost == 0);
  WARN("kill -9: " << kills << " kills, " << accepted.size() << " accepted jobs (" << refused
                   << " submissions cut off unacknowledged), " << reran << " re-run after a kill, "
                   << result_files << " result files all parse, lost " << lost);
  REQUIRE(kills >= 20);
  REQUIRE(accepted.size() >= 60);
  daemon->stop();
  std::filesystem::remove_all(dir);
}

TEST_CASE("faults: a full disk refuses uploads clearly and damages nothing stored", "[faults]") {
  const auto dir = make_temp_dir("brdfmap-fulldisk");
  const auto mount_point = dir / "small";
  std::filesystem::create_directories(mount_point);
  // Why a failure, not a skip: a test that passes without testing anything hides the gap. It
  // carries the ctest label "container" (root, CAP_SYS_ADMIN); `ctest -LE container` leaves it out.
  if (::mount("tmpfs", mount_point.c_str(), "tmpfs", 0, "size=2m") != 0) {
    const std::string reason = std::strerror(errno);
    std::filesystem::remove_all(dir);
    FAIL("cannot mount a 2 MiB tmpfs (" << reason
                                        << "): run as root or in the container to test a full disk");
  }
  struct Unmount {
    std::filesystem::path path;
    ~Unmount() { ::umount2(path.c_str(), MNT_DETACH); }
  } unmount{mount_point};
  const auto data_dir = mount_point / "data";
  {
    DaemonProcess daemon(data_dir.string(), {"--workers", "1", "--max-upload-bytes", "4194304"},
                         (dir / "daemon.log").string());
    Client client{daemon.port()};
    httplib::Client c("127.0.0.1", client.port);
    c.set_read_timeout(120);
    const auto first = c.Post((std::string("/v1/fits") + kFitQuery).c_str(),
                              httplib::Headers{{"Prefer", "wait=60"}},
                              brdfmap::testing::small_csv_table(), "text/csv");
    REQUIRE(first);
    REQUIRE(first->status == 200);
    const std::string first_id = json::parse(first->body).at("id");
    const auto before = json::parse(client.get("/v1/fits/" + first_id)->body);
    REQUIRE(before.at("status") == "succeeded");
    std::map<std::string, std::string> stored;
    for (const auto& e : std::filesystem::recursive_directory_iterator(data_dir)) {
      if (e.is_regular_file()) stored[e.path().string()] = slurp(e.path());
    }

    // Fill the disk with uploads of 600 KB (valid tables: comment padding) until refused.
    std::string big = brdfmap::testing::small_csv_table();
    big += "# " + std::string(600 * 1024, 'p') + "\n";
    int accepted = 0;
    std::optional<httplib::Response> refusal;
    for (int i = 0; i < 20; ++i) {
      auto res = client.post("/v1/fits?quality=draft&name=filler-" + std::to_string(i), big);
      REQUIRE(res);
      if (res->status == 202 || res->status == 200) {
        ++accepted;
        continue;
      }
      refusal = *res;
      break;
    }
    REQUIRE(refusal.has_value());
    INFO("refusal " << refusal->status << ": " << refusal->body);
    REQUIRE((refusal->status == 507 || refusal->status == 503));
    REQUIRE(refusal->get_header_value("Content-Type").find("application/problem+json") == 0);
    const json problem = json::parse(refusal->body);
    REQUIRE(problem.at("detail").get<std::string>().find("disk full") != std::string::npos);
    REQUIRE(accepted >= 1);

    // Nothing already stored changed; the first fit is still served whole.
    for (const auto& [path, bytes] : stored) {
      INFO(path);
      REQUIRE(slurp(path) == bytes);
    }
    const auto after = client.get("/v1/fits/" + first_id);
    REQUIRE(after);
    REQUIRE(after->status == 200);
    REQUIRE(json::parse(after->body) == before);
    REQUIRE(client.get("/v1/fits/" + first_id + "/table")->status == 200);
    REQUIRE(client.get("/livez")->status == 200);
    daemon.stop();
    require_store_parses(data_dir);
    WARN("full disk: " << accepted << " uploads stored, then " << refusal->status << " ("
                       << problem.at("type").get<std::string>() << ")");
  }
  // After a restart on the full disk every acknowledged job is still there.
  DaemonProcess again(data_dir.string(), {"--workers", "0"}, (dir / "daemon2.log").string());
  Client client{again.port()};
  const auto list = client.get("/v1/fits?limit=1000");
  REQUIRE(list);
  REQUIRE(list->status == 200);
  REQUIRE(json::parse(list->body).at("fits").size() >= 2);
  again.stop();
  require_store_parses(data_dir);
}
