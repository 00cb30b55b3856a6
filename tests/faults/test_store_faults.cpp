// Faults of the job store (issue 11): a data directory that turns read-only under a running
// daemon. A DELETE that cannot be stored must say so (507) and leave the job as it was; a final
// status that cannot be stored must not be reported as if it were. Needs root (a tmpfs mount).
#include <sys/mount.h>

#include <catch2/catch.hpp>
#include <httplib.h>
#include <nlohmann/json.hpp>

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

/// A 16 MiB tmpfs under a temporary directory, which the test can remount read-only.
struct SmallDisk {
  std::filesystem::path dir = make_temp_dir("brdfmap-rodisk");
  std::filesystem::path mount_point = dir / "disk";
  std::filesystem::path data = mount_point / "data";
  bool mounted = false;
  SmallDisk() {
    std::filesystem::create_directories(mount_point);
    mounted = ::mount("tmpfs", mount_point.c_str(), "tmpfs", 0, "size=16m") == 0;
  }
  ~SmallDisk() {
    if (mounted) ::umount2(mount_point.c_str(), MNT_DETACH);
    std::error_code ec;
    std::filesystem::remove_all(dir, ec);
  }
  bool set_read_only(bool read_only) {
    const unsigned long flags = MS_REMOUNT | (read_only ? MS_RDONLY : 0);
    return ::mount("tmpfs", mount_point.c_str(), "tmpfs", flags, "size=16m") == 0;
  }
  std::string status_on_disk(const std::string& id) const {
    return json::parse(slurp(data / "jobs" / id / "job.json")).at("status").get<std::string>();
  }
};

httplib::Client client_of(const DaemonProcess& daemon) {
  httplib::Client c("127.0.0.1", daemon.port());
  c.set_connection_timeout(5);
  c.set_read_timeout(120);
  return c;
}

json get_job(httplib::Client& c, const std::string& id) {
  const auto res = c.Get(("/v1/fits/" + id).c_str());
  REQUIRE(res);
  INFO(res->body.substr(0, 400));
  REQUIRE(res->status == 200);
  return json::parse(res->body);
}

void require_problem(const httplib::Result& res, int status) {
  REQUIRE(res);
  INFO("status " << res->status << ", body: " << res->body.substr(0, 400));
  REQUIRE(res->status == status);
  REQUIRE(res->get_header_value("Content-Type").find("application/problem+json") == 0);
  REQUIRE(json::parse(res->body).at("status").get<int>() == status);
}

}  // namespace

TEST_CASE("store faults: DELETE on a read-only data directory answers 507 and keeps the job",
          "[faults][store]") {
  SmallDisk disk;
  if (!disk.mounted) {
    WARN("skipped: cannot mount a tmpfs (" << std::strerror(errno) << "); run as root");
    return;
  }
  std::string finished_id, queued_id;
  {
    DaemonProcess daemon(disk.data.string(), {"--workers", "1"}, (disk.dir / "d1.log").string());
    auto c = client_of(daemon);
    const auto res = c.Post("/v1/fits?quality=draft&M=4&N=4&max_outer_iterations=2",
                            httplib::Headers{{"Prefer", "wait=60"}},
                            brdfmap::testing::small_csv_table(), "text/csv");
    REQUIRE(res);
    REQUIRE(res->status == 200);
    finished_id = json::parse(res->body).at("id");
  }
  DaemonProcess daemon(disk.data.string(), {"--workers", "0"}, (disk.dir / "d2.log").string());
  auto c = client_of(daemon);
  {
    const auto res = c.Post("/v1/fits?quality=draft", brdfmap::testing::small_csv_table(), "text/csv");
    REQUIRE(res);
    REQUIRE(res->status == 202);
    queued_id = json::parse(res->body).at("id");
  }
  const json finished_before = get_job(c, finished_id);
  const json queued_before = get_job(c, queued_id);
  REQUIRE(finished_before.at("status") == "succeeded");
  REQUIRE(queued_before.at("status") == "queued");

  REQUIRE(disk.set_read_only(true));
  for (int round = 0; round < 3; ++round) {
    // A finished job cannot be removed, a queued one cannot be cancelled: 507, unchanged.
    require_problem(c.Delete(("/v1/fits/" + finished_id).c_str()), 507);
    require_problem(c.Delete(("/v1/fits/" + queued_id).c_str()), 507);
    REQUIRE(get_job(c, finished_id) == finished_before);
    REQUIRE(get_job(c, queued_id) == queued_before);
    REQUIRE(c.Get(("/v1/fits/" + finished_id + "/table").c_str())->status == 200);
  }
  REQUIRE(disk.status_on_disk(finished_id) == "succeeded");
  REQUIRE(disk.status_on_disk(queued_id) == "queued");
  REQUIRE(disk.set_read_only(false));

  // Writable again: the same DELETEs work, and stay done after a restart.
  REQUIRE(c.Delete(("/v1/fits/" + finished_id).c_str())->status == 204);
  const auto cancel = c.Delete(("/v1/fits/" + queued_id).c_str());
  REQUIRE(cancel);
  REQUIRE(cancel->status == 200);
  REQUIRE(json::parse(cancel->body).at("status") == "cancelled");
  daemon.stop();
  DaemonProcess again(disk.data.string(), {"--workers", "0"}, (disk.dir / "d3.log").string());
  auto c2 = client_of(again);
  REQUIRE(c2.Get(("/v1/fits/" + finished_id).c_str())->status == 404);
  REQUIRE(get_job(c2, queued_id).at("status") == "cancelled");
  REQUIRE(!std::filesystem::exists(disk.data / "jobs" / finished_id));
}

TEST_CASE("store faults: a final status that cannot be saved is not reported as saved",
          "[faults][store]") {
  SmallDisk disk;
  if (!disk.mounted) {
    WARN("skipped: cannot mount a tmpfs (" << std::strerror(errno) << "); run as root");
    return;
  }
  const auto log = disk.dir / "daemon.log";
  std::string id;
  {
    DaemonProcess daemon(disk.data.string(), {"--workers", "1"}, log.string());
    auto c = client_of(daemon);
    // A fit of a few seconds: long enough to make the disk read-only while it runs.
    const auto res = c.Post("/v1/fits?quality=standard&max_outer_iterations=40&tolerance=1e-12",
                            brdfmap::testing::small_csv_table(), "text/csv");
    REQUIRE(res);
    REQUIRE(res->status == 202);
    id = json::parse(res->body).at("id");
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(30);
    while (get_job(c, id).at("status") != "running") {
      REQUIRE(std::chrono::steady_clock::now() < deadline);
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
    while (disk.status_on_disk(id) != "running") {
      REQUIRE(std::chrono::steady_clock::now() < deadline);
      std::this_thread::sleep_for(std::chrono::milliseconds(2));
    }
    REQUIRE(disk.set_read_only(true));
    INFO("the fit must still be running when the disk turns read-only");
    REQUIRE(disk.status_on_disk(id) == "running");
    REQUIRE(get_job(c, id).contains("progress"));

    // Wait until the worker is done with the job (the log says why nothing was saved).
    const auto done_by = std::chrono::steady_clock::now() + std::chrono::seconds(60);
    while (daemon.read_log().find("job " + id + ": cannot save") == std::string::npos) {
      const json job = get_job(c, id);
      if (job.at("status") != "running") break;  // the old behaviour: reported, not saved
      REQUIRE(std::chrono::steady_clock::now() < done_by);
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
    const json job = get_job(c, id);
    INFO("API: " << job.dump().substr(0, 400) << "\nlog:\n" << daemon.read_log());
    REQUIRE(job.at("status") == disk.status_on_disk(id));
    REQUIRE(job.at("status") == "running");
    REQUIRE(!job.contains("progress"));  // nothing runs it any more
    // Deleting it now cannot be stored either.
    require_problem(c.Delete(("/v1/fits/" + id).c_str()), 507);
    REQUIRE(disk.status_on_disk(id) == "running");
    REQUIRE(disk.set_read_only(false));
    daemon.stop();
  }
  // The next start runs it again and it finishes.
  DaemonProcess again(disk.data.string(), {"--workers", "1"}, log.string());
  auto c = client_of(again);
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(120);
  json job = get_job(c, id);
  while (job.at("status") == "queued" || job.at("status") == "running") {
    REQUIRE(std::chrono::steady_clock::now() < deadline);
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
    job = get_job(c, id);
  }
  REQUIRE(job.at("status") == "succeeded");
  REQUIRE(job.at("attempts").get<int>() == 2);
  REQUIRE(disk.status_on_disk(id) == "succeeded");
}
