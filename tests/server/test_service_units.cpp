// Unit tests of the service's parts without HTTP: configuration parsing, the crash-safe job
// store, the bounded job manager (with a scripted fit runner), the render cache and metrics.
#include <catch2/catch.hpp>

#include <sys/resource.h>
#include <sys/stat.h>
#include <sys/syscall.h>
#include <unistd.h>

#include <atomic>
#include <condition_variable>
#include <mutex>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <optional>
#include <set>
#include <thread>

#include "daemon/http/head_limits.h"
#include "daemon/http/thread_slice.h"
#include "daemon/jobs/finished_jobs.h"
#include "daemon/jobs/job_manager.h"
#include "daemon/store/job_store.h"
#include "daemon/http/metrics.h"
#include "daemon/http/problem.h"
#include "daemon/http/request_framing.h"
#include "daemon/routes/render_cache.h"
#include "daemon/routes/render_flights.h"
#include "daemon/server_config.h"
#include "daemon/jobs/priority_lane.h"
#include "daemon/jobs/render_pool.h"
#include "daemon/jobs/work_slots.h"
#include "math/errors.h"
#include "table/brdf_table.h"
#include <nlohmann/json.hpp>
#include "service_harness.h"

using namespace brdfmap::service;
using brdfmap::service_test::TempDir;

namespace {

ServerConfig parse(const std::vector<std::string>& args,
                   const std::map<std::string, std::string>& env = {}) {
  bool help = false;
  return parse_server_config(args, env, &help);
}

JobRecord record_with(const std::string& key = "", const std::string& hash = "h") {
  JobRecord r;
  r.source_name = "upload";
  r.format = "csv";
  r.encoding = "linear";
  r.content_type = "text/csv";
  r.idempotency_key = key;
  r.request_hash = hash;
  r.options = {{"quality", "draft"}};
  return r;
}

/// A runner that blocks until released, reporting progress in a loop (cancellable).
struct ScriptedRunner {
  std::atomic<bool> release{false};
  std::atomic<int> runs{0};
  FitRunner runner() {
    return [this](const JobRecord&, const JobUpload& upload, const JobProgressSink& progress) {
      ++runs;
      int iteration = 0;
      while (!release) {
        if (!progress(JobProgress{"em", 1, ++iteration, -1.0, 0.5})) {
          throw brdfmap::Cancelled("cancelled");
        }
        std::this_thread::sleep_for(std::chrono::milliseconds(2));
      }
      return FitOutcome{"{\"upload\": " + std::to_string(upload.bytes.size()) + "}\n", false, "", ""};
    };
  }
};

}  // namespace

TEST_CASE("config: defaults, flags, environment and strict errors") {
  const ServerConfig d = parse({});
  CHECK(d.host == "127.0.0.1");
  CHECK(d.port == 8080);
  CHECK(d.data_dir == "./var");
  CHECK(d.workers >= 1);
  CHECK(d.max_upload_bytes >= 34992012u);  // a MERL file fits
  CHECK(d.token.empty());
  const ServerConfig c = parse({"--port=9000", "--workers", "0", "--data-dir", "/tmp/x"},
                               {{"BRDFMAP_PORT", "7000"}, {"BRDFMAP_QUEUE_SIZE", "3"}});
  CHECK(c.port == 9000);  // the flag wins over the environment
  CHECK(c.workers == 0);
  CHECK(c.queue_size == 3);
  CHECK(c.data_dir == "/tmp/x");
  CHECK_THROWS_AS(parse({"--bogus"}), ConfigError);
  CHECK_THROWS_AS(parse({"positional"}), ConfigError);
  CHECK_THROWS_AS(parse({"--port", "65536"}), ConfigError);
  CHECK_THROWS_AS(parse({"--port", "80x"}), ConfigError);
  CHECK_THROWS_AS(parse({"--max-upload-bytes"}), ConfigError);
  CHECK_THROWS_AS(parse({"--log-level", "loud"}), ConfigError);
  CHECK_THROWS_AS(parse({}, {{"BRDFMAP_WORKERS", "-1"}}), ConfigError);
  CHECK_THROWS_AS(parse({}, {{"BRDFMAP_TOKEN", "has space"}}), ConfigError);
  CHECK(parse({}, {{"BRDFMAP_TOKEN", "abc"}}).token == "abc");
  CHECK(d.render_slots >= 1);  // 0 (the default) resolves to the core count
  CHECK(parse({"--render-slots", "3", "--render-wait", "5"}).render_slots == 3);
  CHECK(parse({}, {{"BRDFMAP_RENDER_WAIT", "7"}}).render_wait_s == 7);
  CHECK(parse({"--render-wait", "0"}).render_wait_s == 0);  // refused at once when busy
  CHECK_THROWS_AS(parse({"--render-wait", "-1"}), ConfigError);
  bool help = false;
  parse_server_config({"--help"}, {}, &help);
  CHECK(help);
  bool version = false;
  parse_server_config({"--version"}, {}, &help, &version);
  CHECK(version);
  CHECK_FALSE(help);
  CHECK(server_version_text().rfind("brdfmapd ", 0) == 0);
}

TEST_CASE("config: --store postgres needs a database URL; its settings are refused without it") {
  CHECK(parse({}).store == "embedded");
  const ServerConfig p = parse({"--store", "postgres", "--lease-seconds", "3", "--replica-id", "a1"},
                               {{"BRDFMAP_DATABASE_URL", "postgresql://db/brdfmap"}});
  CHECK(p.store == "postgres");
  CHECK(p.database_url == "postgresql://db/brdfmap");
  CHECK(p.lease_seconds == 3);
  CHECK(p.replica_id == "a1");
  TempDir dir("config-url");
  const std::string file = dir.path() + "/url";
  std::ofstream(file) << "host=/run/db dbname=brdfmap\n";
  // The file wins over the environment; its trailing newline is not part of the URL.
  CHECK(parse({"--store=postgres", "--database-url-file", file},
              {{"BRDFMAP_DATABASE_URL", "postgresql://other"}})
            .database_url == "host=/run/db dbname=brdfmap");
  CHECK_THROWS_WITH(parse({"--store", "postgres"}),
                    Catch::Contains("BRDFMAP_DATABASE_URL") && Catch::Contains("--database-url-file"));
  CHECK_THROWS_WITH(parse({"--store", "postgres", "--database-url-file", dir.path() + "/missing"}),
                    Catch::Contains("cannot read"));
  CHECK_THROWS_WITH(parse({"--store", "sqlite"}), Catch::Contains("one of embedded, postgres"));
  CHECK_THROWS_WITH(parse({"--lease-seconds", "5"}), Catch::Contains("--store postgres only"));
  CHECK_THROWS_AS(parse({}, {{"BRDFMAP_REPLICA_ID", "x"}}), ConfigError);
  CHECK_THROWS_AS(parse({"--store", "postgres", "--lease-seconds", "0"},
                        {{"BRDFMAP_DATABASE_URL", "x"}}),
                  ConfigError);
  CHECK_THROWS_AS(parse({"--store", "postgres", "--replica-id", "has space"},
                        {{"BRDFMAP_DATABASE_URL", "x"}}),
                  ConfigError);
  // An environment shared with embedded daemons may carry the URL: not an error there.
  CHECK(parse({}, {{"BRDFMAP_DATABASE_URL", "postgresql://db"}}).store == "embedded");
}

TEST_CASE("job store: atomic files, reload, and half-written jobs dropped") {
  TempDir dir("job-store");
  JobStore store(dir.path() + "/nested/var");
  JobRecord r = record_with("k1");
  r.id = new_job_id();
  r.created_at = now_rfc3339();
  store.create(r, "upload bytes");
  store.save_result(r.id, "{\"x\": 1}");
  r.status = JobStatus::succeeded;
  store.save_record(r);
  // A folder without job.json was never acknowledged: load_all removes it.
  const std::string orphan = dir.path() + "/nested/var/jobs/00000000000000ff";
  std::filesystem::create_directories(orphan);
  std::ofstream(orphan + "/upload") << "partial";
  // A leftover temporary file from a crash is ignored.
  std::ofstream(dir.path() + "/nested/var/jobs/" + r.id + "/.job.json.tmp") << "{broken";
  std::vector<std::string> problems;
  const auto loaded = store.load_all(&problems);
  CHECK(problems.empty());
  REQUIRE(loaded.size() == 1);
  CHECK(loaded[0].id == r.id);
  CHECK(loaded[0].status == JobStatus::succeeded);
  CHECK(loaded[0].idempotency_key == "k1");
  CHECK(loaded[0].options == r.options);
  CHECK(store.load_upload(r.id) == "upload bytes");
  CHECK(*store.load_result(r.id) == "{\"x\": 1}");
  CHECK(!std::filesystem::exists(orphan));
  store.remove(r.id);
  CHECK(store.load_all(nullptr).empty());
  CHECK(new_job_id() != new_job_id());
  CHECK(new_job_id().size() == 16);
}

TEST_CASE("job manager: bounded queue, idempotency, cancel, and re-queue after restart") {
  TempDir dir("job-manager");
  JobStore store(dir.path());
  ScriptedRunner script;
  std::vector<std::string> outcomes;
  std::mutex outcomes_mutex;
  std::string finished_id, queued_id;
  {
    JobManager jobs(store, 1, 1, script.runner(), [&](const std::string& o, double) {
      std::lock_guard<std::mutex> lock(outcomes_mutex);
      outcomes.push_back(o);
    });
    jobs.start();
    const auto first = jobs.submit(record_with("key-a", "h1"), "aaa");
    CHECK(!first.replayed);
    // Wait until the single worker holds the first job; the queue (size 1) is then empty.
    while (jobs.running_count() == 0) std::this_thread::sleep_for(std::chrono::milliseconds(1));
    const auto replay = jobs.submit(record_with("key-a", "h1"), "aaa");
    CHECK(replay.replayed);
    CHECK(replay.job.record.id == first.job.record.id);
    try {
      jobs.submit(record_with("key-a", "other"), "bbb");
      FAIL("a reused key with another body must be rejected");
    } catch (const ApiError& e) {
      CHECK(e.status() == 422);
    }
    const auto second = jobs.submit(record_with(), "bb");
    queued_id = second.job.record.id;
    try {
      jobs.submit(record_with(), "cc");
      FAIL("the queue of size 1 is full");
    } catch (const ApiError& e) {
      CHECK(e.status() == 503);
      CHECK(e.headers().at("Retry-After") == "5");
    }
    // The worker reports "starting" until the runner's first progress call; wait (bounded)
    // for the runner's own stage rather than racing it.
    std::optional<JobSnapshot> running;
    for (int i = 0; i < 5000; ++i) {
      running = jobs.get(first.job.record.id);
      if (running && running->progress && running->progress->stage == "em") break;
      std::this_thread::sleep_for(std::chrono::milliseconds(1));
    }
    REQUIRE(running);
    CHECK(running->record.status == JobStatus::running);
    REQUIRE(running->progress);
    CHECK(running->progress->stage == "em");
    // Cancel the running job through its progress callback.
    JobSnapshot cancelled;
    CHECK(jobs.cancel_or_remove(first.job.record.id, &cancelled) ==
          JobManager::DeleteOutcome::cancelled);
    const auto after = jobs.wait_finished(first.job.record.id, std::chrono::seconds(10));
    REQUIRE(after);
    CHECK(after->record.status == JobStatus::cancelled);
    // Now the second one runs; stop() interrupts it and leaves it queued on disk.
    while (jobs.running_count() == 0) std::this_thread::sleep_for(std::chrono::milliseconds(1));
    jobs.stop();
    CHECK(jobs.get(queued_id)->record.status == JobStatus::queued);
  }
  {
    script.release = true;
    JobManager jobs(store, 1, 1, script.runner());
    jobs.start();
    const auto done = jobs.wait_finished(queued_id, std::chrono::seconds(10));
    REQUIRE(done);
    CHECK(done->record.status == JobStatus::succeeded);
    CHECK(done->record.attempts == 2);  // interrupted once, then run to the end
    CHECK(*jobs.result_json(queued_id) == "{\"upload\": 2}\n");
    // The idempotency key survives the restart.
    const auto replay = jobs.list_page("", "", 10);
    REQUIRE(replay);
    CHECK(replay->jobs.size() == 2);
    CHECK(jobs.cancel_or_remove(queued_id, nullptr) == JobManager::DeleteOutcome::removed);
    CHECK(!jobs.get(queued_id));
  }
  CHECK(outcomes == std::vector<std::string>{"cancelled"});
}

TEST_CASE("job manager: a job cancelled while queued lets go of its parsed upload") {
  // A cancelled job stays listed until a second DELETE; the table parsed for a run that never
  // comes must not stay with it (a client that uploads and cancels grew the daemon by the
  // table's size per job, without bound).
  TempDir dir("job-manager-parsed");
  JobStore store(dir.path());
  ScriptedRunner script;
  JobManager jobs(store, 0, 4, script.runner());  // 0 workers: submitted jobs stay queued
  jobs.start();
  std::vector<std::weak_ptr<const brdfmap::BrdfTable>> tables;
  std::vector<std::string> ids;
  for (int i = 0; i < 3; ++i) {
    auto table = std::make_shared<const brdfmap::BrdfTable>();
    tables.push_back(table);
    ids.push_back(jobs.submit(record_with(), "x", std::move(table)).job.record.id);
  }
  for (const auto& t : tables) CHECK(!t.expired());  // held for the run
  for (const std::string& id : ids) {
    CHECK(jobs.cancel_or_remove(id, nullptr) == JobManager::DeleteOutcome::cancelled);
  }
  CHECK(jobs.job_count() == 3);
  CHECK(jobs.queue_depth() == 0);
  for (const auto& t : tables) CHECK(t.expired());
  for (const std::string& id : ids) {
    CHECK(jobs.get(id)->record.status == JobStatus::cancelled);
    CHECK(jobs.cancel_or_remove(id, nullptr) == JobManager::DeleteOutcome::removed);
  }
  CHECK(jobs.job_count() == 0);
  CHECK(script.runs == 0);
}

TEST_CASE("job manager: list pages walk the newest-first order from the cursor") {
  TempDir dir("job-manager-pages");
  JobStore store(dir.path());
  // Seven stored jobs, three created in the same millisecond (the id decides among them), two
  // failed (one DELETE removes a finished job).
  const std::vector<std::string> times{"2026-01-01T00:00:01.000Z", "2026-01-01T00:00:02.000Z",
                                       "2026-01-01T00:00:02.000Z", "2026-01-01T00:00:02.000Z",
                                       "2026-01-01T00:00:03.250Z", "2026-01-01T00:00:04.000Z",
                                       "2026-01-01T00:00:05.999Z"};
  std::vector<std::pair<std::string, std::string>> order;
  for (std::size_t k = 0; k < times.size(); ++k) {
    JobRecord r = record_with();
    r.id = new_job_id();
    r.created_at = times[k];
    r.status = (k == 2 || k == 4) ? JobStatus::failed : JobStatus::queued;
    store.create(r, "x");
    order.emplace_back(r.created_at, r.id);
  }
  std::sort(order.rbegin(), order.rend());
  std::vector<std::string> all;
  for (const auto& [at, id] : order) all.push_back(id);
  ScriptedRunner script;
  JobManager jobs(store, 0, 16, script.runner());  // 0 workers: nothing changes by itself
  jobs.start();
  using Page = std::pair<std::vector<std::string>, bool>;
  const auto page = [&](const std::string& status, const std::string& after, std::size_t limit) {
    const auto got = jobs.list_page(status, after, limit);
    if (!got) return Page{{"gone"}, false};
    Page ids{{}, got->more};
    for (const JobSnapshot& j : got->jobs) ids.first.push_back(j.record.id);
    return ids;
  };
  const auto slice = [&](std::size_t from, std::size_t to) {
    return std::vector<std::string>(all.begin() + from, all.begin() + to);
  };
  CHECK(page("", "", 3) == Page{slice(0, 3), true});
  CHECK(page("", all[2], 3) == Page{slice(3, 6), true});
  CHECK(page("", all[5], 3) == Page{slice(6, 7), false});
  // The boundary: exactly `limit` jobs left is a page without more.
  CHECK(page("", "", 7) == Page{all, false});
  CHECK(page("", "", 6) == Page{slice(0, 6), true});
  CHECK(page("", all[3], 3) == Page{slice(4, 7), false});
  // After the oldest: an empty page, not a missing cursor.
  CHECK(page("", all[6], 3) == Page{{}, false});
  // A status filter; the cursor marks its place whatever its own status.
  std::vector<std::string> failed;
  for (const std::string& id : all) {
    if (jobs.get(id)->record.status == JobStatus::failed) failed.push_back(id);
  }
  REQUIRE(failed.size() == 2);
  CHECK(page("failed", "", 1) == Page{{failed[0]}, true});
  CHECK(page("failed", failed[0], 1) == Page{{failed[1]}, false});
  CHECK(page("succeeded", "", 5) == Page{{}, false});
  // A job deleted between two pages is left out of the next one; nothing else moves; its id
  // is no cursor any more.
  const std::size_t gone = static_cast<std::size_t>(
      std::find(all.begin(), all.end(), failed[0]) - all.begin());
  REQUIRE(jobs.cancel_or_remove(failed[0], nullptr) == JobManager::DeleteOutcome::removed);
  std::vector<std::string> rest = all;
  rest.erase(rest.begin() + static_cast<std::ptrdiff_t>(gone));
  CHECK(page("", "", 7) == Page{rest, false});
  CHECK(page("", failed[0], 3) == Page{{"gone"}, false});
  CHECK(page("", "0123456789abcdef", 3) == Page{{"gone"}, false});
  // A new job comes first and shifts no later page.
  const std::string newest = jobs.submit(record_with(), "y").job.record.id;
  CHECK(page("", "", 1) == Page{{newest}, true});
  CHECK(page("", rest[1], 2) == Page{{rest[2], rest[3]}, true});
}

TEST_CASE("render cache: least recently used entries leave first, budget respected") {
  RenderCache cache(100);
  cache.put("a|1", std::string(40, 'a'));
  cache.put("b|1", std::string(40, 'b'));
  CHECK(cache.get("a|1"));  // a is now the most recent
  cache.put("c|1", std::string(40, 'c'));
  CHECK(cache.get("a|1"));
  CHECK(!cache.get("b|1"));
  CHECK(cache.bytes() <= 100);
  cache.put("huge", std::string(200, 'x'));
  CHECK(!cache.get("huge"));
  cache.erase_prefix("a|");
  CHECK(!cache.get("a|1"));
  CHECK(cache.get("c|1"));
}

TEST_CASE("render flights: concurrent identical misses are made once and share the bytes") {
  RenderFlights flights;
  std::atomic<int> made{0};
  std::atomic<bool> release{false};
  const auto make = [&]() -> RenderFlights::Rendered {
    ++made;
    while (!release) std::this_thread::sleep_for(std::chrono::milliseconds(1));
    return {std::make_shared<const std::string>("png bytes"), "\"tag\""};
  };
  const auto shared = [](const std::exception_ptr&) { return true; };
  const auto stays = [] { return false; };
  constexpr int kCallers = 6;
  std::vector<RenderFlights::Rendered> got(kCallers);
  std::vector<std::thread> callers;
  for (int i = 0; i < kCallers; ++i) {
    callers.emplace_back([&, i] { got[static_cast<std::size_t>(i)] = flights.run("a|plot", make, shared, stays, std::chrono::milliseconds(5)); });
  }
  // Another key is not held up by this one's flight.
  std::thread other([&] {
    const auto r = flights.run("b|plot", [] { return RenderFlights::Rendered{std::make_shared<const std::string>("b"), "b"}; },
                               shared, stays);
    CHECK(*r.bytes == "b");
  });
  other.join();
  while (flights.waiting() < kCallers - 1) std::this_thread::sleep_for(std::chrono::milliseconds(1));
  CHECK(made == 1);
  CHECK(flights.in_flight() == 1);
  release = true;
  for (auto& t : callers) t.join();
  CHECK(made == 1);
  CHECK(flights.joined() == kCallers - 1);
  for (const auto& r : got) {
    REQUIRE(r.bytes);
    CHECK(r.bytes == got[0].bytes);  // one buffer, not copies
    CHECK(r.etag == "\"tag\"");
  }
  CHECK(flights.in_flight() == 0);
  // Once the flight ended, the next miss makes the bytes again (the cache, not the flight, keeps them).
  release = true;
  flights.run("a|plot", make, shared, stays);
  CHECK(made == 2);
}

TEST_CASE("render flights: a failure is shared unless the leader's client left; a waiter whose client left gives up") {
  RenderFlights flights;
  const auto stays = [] { return false; };
  const auto not_client_gone = [](const std::exception_ptr& e) {
    try {
      std::rethrow_exception(e);
    } catch (const ApiError& a) {
      return a.type_slug() != "client-gone";
    }
  };
  std::atomic<int> made{0};
  std::atomic<bool> release{false};
  // The leader fails with an error of the render itself: its follower gets the same error.
  const auto fails = [&]() -> RenderFlights::Rendered {
    ++made;
    while (!release) std::this_thread::sleep_for(std::chrono::milliseconds(1));
    throw ApiError(409, "not-gridded", "scattered");
  };
  std::thread leader([&] { CHECK_THROWS_WITH(flights.run("k", fails, not_client_gone, stays), "scattered"); });
  while (made == 0) std::this_thread::sleep_for(std::chrono::milliseconds(1));
  std::thread follower([&] {
    CHECK_THROWS_WITH(flights.run("k", fails, not_client_gone, stays, std::chrono::milliseconds(5)), "scattered");
  });
  while (flights.waiting() == 0) std::this_thread::sleep_for(std::chrono::milliseconds(1));
  release = true;
  leader.join();
  follower.join();
  CHECK(made == 1);

  // The leader's own client left: its follower does not get that 503, it renders instead.
  made = 0;
  release = false;
  const auto leader_gone = [&]() -> RenderFlights::Rendered {
    ++made;
    while (!release) std::this_thread::sleep_for(std::chrono::milliseconds(1));
    throw ApiError(503, "client-gone", "left");
  };
  const auto renders = [&]() -> RenderFlights::Rendered {
    ++made;
    return {std::make_shared<const std::string>("bytes"), "t"};
  };
  std::thread gone_leader([&] { CHECK_THROWS_WITH(flights.run("k", leader_gone, not_client_gone, stays), "left"); });
  while (made == 0) std::this_thread::sleep_for(std::chrono::milliseconds(1));
  std::optional<std::string> second_got;
  std::thread second([&] { second_got = *flights.run("k", renders, not_client_gone, stays, std::chrono::milliseconds(5)).bytes; });
  while (flights.waiting() == 0) std::this_thread::sleep_for(std::chrono::milliseconds(1));
  release = true;
  gone_leader.join();
  second.join();
  CHECK(made == 2);
  REQUIRE(second_got);
  CHECK(*second_got == "bytes");

  // A follower whose client leaves while the leader renders gives up at its next poll.
  release = false;
  const auto slow = [&]() -> RenderFlights::Rendered {
    while (!release) std::this_thread::sleep_for(std::chrono::milliseconds(1));
    return {std::make_shared<const std::string>("late"), "t"};
  };
  std::thread slow_leader([&] { CHECK(*flights.run("k", slow, not_client_gone, stays).bytes == "late"); });
  while (flights.in_flight() == 0) std::this_thread::sleep_for(std::chrono::milliseconds(1));
  std::atomic<int> polls{0};
  CHECK_THROWS_AS(flights.run("k", slow, not_client_gone, [&] { return ++polls >= 3; }, std::chrono::milliseconds(5)),
                  FlightAbandoned);
  release = true;
  slow_leader.join();
  CHECK(flights.in_flight() == 0);
  CHECK(flights.waiting() == 0);
}

TEST_CASE("head meter: request line, header lines, field count and head size bounded") {
  HeadLimits limits;
  limits.max_request_line = 20;
  limits.max_field_line = 30;
  limits.max_fields = 3;
  limits.max_head = 200;
  auto feed = [&](const std::string& text) {
    HeadMeter m(limits);
    return m.feed(text.data(), text.size());
  };
  CHECK(feed("GET / HTTP/1.1\r\nA: 1\r\nB: 2\r\n\r\n") == HeadViolation::none);
  CHECK(feed("GET /" + std::string(30, 'a')) == HeadViolation::request_line_too_long);
  CHECK(feed("GET / HTTP/1.1\r\nX: " + std::string(40, 'b')) == HeadViolation::field_too_long);
  CHECK(feed("GET / HTTP/1.1\r\nA: 1\r\nB: 2\r\nC: 3\r\nD: 4\r\n") == HeadViolation::too_many_fields);
  std::string big = "GET / HTTP/1.1\r\n";
  limits.max_fields = 100;
  for (int i = 0; i < 20; ++i) big += "H: 0123456789\r\n";
  CHECK(feed(big) == HeadViolation::head_too_large);
  // Bare "\n" line ends count as line ends; empty lines before the request line are skipped.
  CHECK(feed("\r\n\nGET / HTTP/1.1\nA: 1\n\n") == HeadViolation::none);
  // After the head's empty line nothing is counted (a body) until start().
  HeadMeter m(limits);
  const std::string head = "POST / HTTP/1.1\r\nContent-Length: 500\r\n\r\n";
  CHECK(m.feed(head.data(), head.size()) == HeadViolation::none);
  CHECK(!m.in_head());
  const std::string body(500, 'x');
  CHECK(m.feed(body.data(), body.size()) == HeadViolation::none);
  CHECK(m.read_ahead() == 500);  // counted as read ahead, not as head
  m.start();
  CHECK(m.read_ahead() == 0);
  CHECK(m.in_head());
  CHECK(m.feed(body.data(), body.size()) == HeadViolation::request_line_too_long);
  // A line split over reads, "\r" at the end of one read and "\n" at the start of the next.
  HeadMeter split(limits);
  const std::string a = "GET / HTTP/1.1\r", b = "\n\r", c = "\n";
  CHECK(split.feed(a.data(), a.size()) == HeadViolation::none);
  CHECK(split.feed(b.data(), b.size()) == HeadViolation::none);
  CHECK(split.in_head());
  CHECK(split.feed(c.data(), c.size()) == HeadViolation::none);
  CHECK(!split.in_head());
  // Two requests in one read: the second is read ahead of the first's (empty) body.
  HeadMeter two(limits);
  const std::string pipelined = "GET / HTTP/1.1\r\n\r\nGET /x HTTP/1.1\r\n\r\n";
  CHECK(two.feed(pipelined.data(), pipelined.size()) == HeadViolation::none);
  CHECK(two.read_ahead() == std::string("GET /x HTTP/1.1\r\n\r\n").size());
  CHECK(head_violation_status(HeadViolation::request_line_too_long) == 414);
  CHECK(head_violation_status(HeadViolation::too_many_fields) == 431);
}

TEST_CASE("request framing: one strict judge of where each request ends") {
  // Fed whole and one byte at a time, the judge reaches the same verdict.
  auto judge = [](const std::string& text, std::size_t body_limit = SIZE_MAX) {
    RequestFraming whole(body_limit), bytewise(body_limit);
    const auto a = whole.feed(text.data(), text.size());
    std::optional<FramingRefusal> b;
    for (std::size_t i = 0; i < text.size() && !b; ++i) b = bytewise.feed(text.data() + i, 1);
    CHECK(a.has_value() == b.has_value());
    if (a && b) CHECK(a->status == b->status);
    return a ? a->status : 0;
  };
  const std::string post = "POST /v1/fits HTTP/1.1\r\nHost: h\r\n";
  CHECK(judge(post + "Content-Length: 5\r\n\r\nhello") == 0);
  CHECK(judge(post + "Transfer-Encoding: chunked\r\n\r\n5;a=b\r\nhello\r\n0\r\n\r\n") == 0);
  CHECK(judge("\r\nGET / HTTP/1.0\r\n\r\n") == 0);  // an empty line before a request
  CHECK(judge(post + "Transfer-Encoding: chunked\r\n\r\nzz\r\n") == 400);
  CHECK(judge(post + "Transfer-Encoding: chunked\r\n\r\n5\r\nhelloGET") == 400);
  CHECK(judge(post + "Transfer-Encoding: chunked\r\n\r\n5 \r\nhello\r\n0\r\n\r\n") == 400);
  CHECK(judge(post + "Transfer-Encoding: chunked\r\n\r\n0\r\nX: 1\r\n\r\n") == 400);
  CHECK(judge(post + "Transfer-Encoding: chunked\r\n\r\n" + std::string(5000, '0')) == 400);
  CHECK(judge(post + "Content-Length : 5\r\n\r\nhello") == 400);
  CHECK(judge(post + "X: 1\r\n Content-Length: 5\r\n\r\nhello") == 400);
  CHECK(judge("GET / HTTP/1.1\nHost: h\n\n") == 400);
  CHECK(judge(post + "Content-Length: 5\r\nContent-Length: 5\r\n\r\nhello") == 400);
  CHECK(judge(post + "Content-Length: 5\r\nTransfer-Encoding: chunked\r\n\r\n") == 400);
  CHECK(judge(post + "Transfer-Encoding: gzip\r\n\r\n") == 400);
  CHECK(judge(post + "X: a\x01b\r\n\r\n") == 400);
  CHECK(judge("GET / HTTP/2.0\r\n\r\n") == 400);
  // The body limit: chunk sizes are added up before their data is read.
  CHECK(judge(post + "Transfer-Encoding: chunked\r\n\r\n4\r\nabcd\r\n", 6) == 0);
  CHECK(judge(post + "Transfer-Encoding: chunked\r\n\r\n4\r\nabcd\r\n4\r\n", 6) == 413);
  // Requests in sequence; the raw Authorization of the served one; pipelining.
  RequestFraming f;
  const std::string one = "GET /a HTTP/1.1\r\nAuthorization: Bearer ab%41cd \r\n\r\n";
  CHECK(!f.feed(one.data(), one.size()));
  CHECK(f.raw_authorization() == std::optional<std::string>("Bearer ab%41cd"));
  CHECK(!f.pipelined());
  const std::string two = "GET /b HTTP/1.1\r\n\r\n";
  CHECK(!f.feed(two.data(), two.size()));
  CHECK(f.pipelined());
  f.next_request();
  CHECK(!f.raw_authorization());
  CHECK(!f.pipelined());
}

TEST_CASE("work slots: at most `capacity` holders, a bounded wait, freed on release") {
  WorkSlots slots(2);
  auto first = slots.acquire(std::chrono::milliseconds(10));
  auto second = slots.acquire(std::chrono::milliseconds(10));
  REQUIRE(first);
  REQUIRE(second);
  CHECK(slots.in_use() == 2);
  const auto t0 = std::chrono::steady_clock::now();
  CHECK(!slots.acquire(std::chrono::milliseconds(50)));  // full: times out
  CHECK(std::chrono::steady_clock::now() - t0 >= std::chrono::milliseconds(50));
  // A waiter gets the slot as soon as a holder lets go.
  std::atomic<bool> got{false};
  std::thread waiter([&] { got = slots.acquire(std::chrono::seconds(10)).has_value(); });
  while (slots.waiting() == 0) std::this_thread::sleep_for(std::chrono::milliseconds(1));
  first.reset();
  waiter.join();
  CHECK(got);
  CHECK(slots.in_use() == 1);  // the waiter's lease ended with its thread's expression
  // Many threads, never more than two inside.
  std::atomic<int> inside{0}, most{0};
  std::vector<std::thread> pool;
  for (int t = 0; t < 8; ++t) {
    pool.emplace_back([&] {
      for (int i = 0; i < 50; ++i) {
        auto lease = slots.acquire(std::chrono::seconds(10));
        if (!lease) continue;
        const int now = ++inside;
        int seen = most.load();
        while (now > seen && !most.compare_exchange_weak(seen, now)) {
        }
        --inside;
      }
    });
  }
  for (auto& t : pool) t.join();
  CHECK(most.load() == 1);  // `second` is still held: one slot left for the eight threads
  second.reset();
  CHECK(slots.in_use() == 0);
}

TEST_CASE("connection threads: each asks for the short time slice and keeps its nice value") {
  // Whether this kernel keeps a custom slice at all (EEVDF, Linux 6.12+): a thread of the test
  // asks for one and reads it back. Where it does not, the connection threads cannot be seen
  // to have one either.
  std::optional<std::chrono::nanoseconds> probe;
  std::thread([&] {
    if (request_time_slice(std::chrono::microseconds(700))) probe = current_time_slice();
  }).join();
  if (probe != std::chrono::nanoseconds(std::chrono::microseconds(700))) {
    WARN("this kernel does not keep a thread's time slice; nothing to check");
    return;
  }
  // Two connection threads of the pool brdfmapd serves requests with, and the slice and nice
  // value each one runs a task at.
  MeteredTaskQueue queue(2);
  std::mutex mutex;
  std::condition_variable done;
  std::vector<std::pair<std::optional<std::chrono::nanoseconds>, int>> seen;
  for (int i = 0; i < 4; ++i) {
    queue.enqueue([&] {
      const auto slice = current_time_slice();
      const int nice = getpriority(PRIO_PROCESS, static_cast<id_t>(syscall(SYS_gettid)));
      std::lock_guard<std::mutex> lock(mutex);
      seen.emplace_back(slice, nice);
      done.notify_all();
    });
  }
  {
    std::unique_lock<std::mutex> lock(mutex);
    REQUIRE(done.wait_for(lock, std::chrono::seconds(10), [&] { return seen.size() == 4; }));
  }
  queue.shutdown();
  const int own_nice = getpriority(PRIO_PROCESS, static_cast<id_t>(syscall(SYS_gettid)));
  for (const auto& [slice, nice] : seen) {
    CHECK(slice == std::chrono::nanoseconds(kConnectionThreadSlice));
    CHECK(nice == own_nice);
  }
  // The caller's own slice is not changed.
  CHECK(current_time_slice() != std::chrono::nanoseconds(kConnectionThreadSlice));
}

TEST_CASE("thread slice: a bulk request runs on the longer slice until it ends; only a thread "
          "on the connection threads' slice changes") {
  std::optional<std::chrono::nanoseconds> probe;
  std::thread([&] {
    if (request_time_slice(kConnectionThreadSlice)) probe = current_time_slice();
  }).join();
  if (probe != std::chrono::nanoseconds(kConnectionThreadSlice)) {
    WARN("this kernel does not keep a thread's time slice; nothing to check");
    return;
  }
  std::optional<std::chrono::nanoseconds> during, twice, after, other_before, other_during;
  std::thread([&] {
    REQUIRE(request_time_slice(kConnectionThreadSlice));
    begin_bulk_request();
    during = current_time_slice();
    begin_bulk_request();  // already on it: nothing changes, one end restores
    twice = current_time_slice();
    end_bulk_request();
    after = current_time_slice();
    end_bulk_request();  // nothing to restore
  }).join();
  CHECK(during == std::chrono::nanoseconds(kBulkRequestSlice));
  CHECK(twice == std::chrono::nanoseconds(kBulkRequestSlice));
  CHECK(after == std::chrono::nanoseconds(kConnectionThreadSlice));
  std::thread([&] {
    REQUIRE(request_time_slice(std::chrono::microseconds(700)));  // not a connection thread's
    other_before = current_time_slice();
    begin_bulk_request();
    other_during = current_time_slice();
    end_bulk_request();
  }).join();
  CHECK(other_during == other_before);
}

TEST_CASE("thread slice: asking keeps a lowered nice value") {
  std::optional<std::chrono::nanoseconds> slice;
  int nice_after = -100;
  bool asked = false;
  std::thread([&] {
    (void)setpriority(PRIO_PROCESS, static_cast<id_t>(syscall(SYS_gettid)), 9);
    asked = request_time_slice(std::chrono::microseconds(500));
    slice = current_time_slice();
    nice_after = getpriority(PRIO_PROCESS, static_cast<id_t>(syscall(SYS_gettid)));
  }).join();
  CHECK(asked);
  CHECK(nice_after == 9);  // sched_setattr sets the nice value too: the current one is passed
  CHECK(slice.has_value());
}

TEST_CASE("render pool: its threads run at the lowered nice value, the caller's does not change") {
  const int own_nice = getpriority(PRIO_PROCESS, static_cast<id_t>(syscall(SYS_gettid)));
  // Seven steps below the caller, counted from its nice value (also under `nice`).
  const int lowered = own_nice + 7;
  REQUIRE(lowered <= 19);  // else the pool could not be seen to lower by seven
  RenderPool pool(2, 7);
  const std::vector<pid_t> ids = pool.thread_ids();
  REQUIRE(ids.size() == 2);
  for (const pid_t id : ids) {
    errno = 0;
    CHECK(getpriority(PRIO_PROCESS, static_cast<id_t>(id)) == lowered);
    CHECK(errno == 0);
  }
  // The work runs on one of them, at that priority, and its value comes back to the caller.
  const auto ran_on = pool.run([] { return static_cast<pid_t>(syscall(SYS_gettid)); }, {});
  CHECK(std::find(ids.begin(), ids.end(), ran_on) != ids.end());
  CHECK(pool.run([] { return getpriority(PRIO_PROCESS, static_cast<id_t>(syscall(SYS_gettid))); }, {}) == lowered);
  CHECK(getpriority(PRIO_PROCESS, static_cast<id_t>(syscall(SYS_gettid))) == own_nice);
  // What the work throws reaches the caller.
  CHECK_THROWS_WITH(pool.run([]() -> int { throw ApiError(409, "not-gridded", "scattered"); }, {}),
                    "scattered");
}

TEST_CASE("render pool: work its waiter gave up on before it started never runs, and stop joins") {
  RenderPool pool(1, 5);
  std::atomic<bool> release{false}, blocker_started{false}, late_ran{false};
  std::thread blocker([&] {
    pool.run([&] {
      blocker_started = true;
      while (!release) std::this_thread::sleep_for(std::chrono::milliseconds(1));
      return 0;
    }, {});
  });
  while (!blocker_started) std::this_thread::sleep_for(std::chrono::milliseconds(1));
  // The one thread is busy: this waits in the queue, then its client "leaves".
  std::atomic<int> polls{0};
  CHECK_THROWS_AS(pool.run([&] { late_ran = true; return 0; }, [&] { return ++polls >= 3; },
                           std::chrono::milliseconds(5)),
                  RenderAbandoned);
  CHECK(pool.queued() == 0);  // dropped from the queue, not left behind
  release = true;
  blocker.join();
  CHECK(pool.run([] { return 1; }, {}) == 1);  // the thread took the next work, not the dropped one
  CHECK(!late_ran);
  // Work already running when its waiter leaves finishes, owning what it uses.
  auto finished = std::make_shared<std::atomic<bool>>(false);
  std::atomic<bool> running{false};
  CHECK_THROWS_AS(pool.run([finished, &running] {
                    running = true;
                    std::this_thread::sleep_for(std::chrono::milliseconds(50));
                    *finished = true;
                    return 0;
                  }, [&] { return running.load(); }, std::chrono::milliseconds(5)),
                  RenderAbandoned);
  pool.stop();  // joins after the running work
  CHECK(*finished);
  CHECK_THROWS_AS(pool.run([] { return 0; }, {}), RenderAbandoned);  // stopped: refused, no hang
}

TEST_CASE("upload lane: the work runs at the lowered nice value and its errors reach the caller") {
  const int own_nice = getpriority(PRIO_PROCESS, static_cast<id_t>(syscall(SYS_gettid)));
  const int lowered = own_nice + 6;  // six steps below the caller
  REQUIRE(lowered <= 19);  // else the lane could not be seen to lower by six
  PriorityLane lane(2, 6);
  REQUIRE(lane.thread_ids().size() == 2);
  const auto tid = [] { return static_cast<pid_t>(syscall(SYS_gettid)); };
  const pid_t caller = tid();
  const std::function<bool()> stays = [] { return false; };
  const pid_t ran_on = lane.run(tid, std::chrono::seconds(1), stays);
  CHECK(ran_on != caller);
  const auto ids = lane.thread_ids();
  CHECK(std::find(ids.begin(), ids.end(), ran_on) != ids.end());
  CHECK(lane.run([] { return getpriority(PRIO_PROCESS, static_cast<id_t>(syscall(SYS_gettid))); },
                 std::chrono::seconds(1), stays) == lowered);
  CHECK(getpriority(PRIO_PROCESS, static_cast<id_t>(syscall(SYS_gettid))) == own_nice);
  // A bad table's error comes back to the connection thread (its 400), the slot is given back.
  CHECK_THROWS_WITH(lane.run([]() -> int { throw brdfmap::FormatError("upload: line 3: bad"); },
                             std::chrono::seconds(1), stays),
                    "upload: line 3: bad");
  CHECK(lane.in_use() == 0);
  // The work may use what its caller owns: it always ends before run returns.
  const std::string body(1000, 'x');
  CHECK(lane.run([&body] { return body.size(); }, std::chrono::seconds(1), stays) == 1000);
}

TEST_CASE("upload lane: at most `threads` parses at once; a caller beyond them is refused after its wait") {
  PriorityLane lane(1, 5);
  std::atomic<bool> release{false}, started{false};
  std::atomic<int> running{0}, most{0};
  const std::function<bool()> stays = [] { return false; };
  auto slow = [&] {
    const int now = ++running;
    most = std::max(most.load(), now);
    started = true;
    while (!release) std::this_thread::sleep_for(std::chrono::milliseconds(1));
    --running;
    return 1;
  };
  std::thread first([&] { CHECK(lane.run(slow, std::chrono::seconds(30), stays) == 1); });
  while (!started) std::this_thread::sleep_for(std::chrono::milliseconds(1));
  // The one slot is held: a caller waits at most its wait, then LaneBusy (the 503), and its
  // work never runs.
  std::atomic<bool> refused_ran{false};
  const auto t0 = std::chrono::steady_clock::now();
  CHECK_THROWS_AS(lane.run([&] { refused_ran = true; return 0; }, std::chrono::milliseconds(150), stays),
                  LaneBusy);
  const auto waited = std::chrono::steady_clock::now() - t0;
  CHECK(waited >= std::chrono::milliseconds(140));
  CHECK(waited < std::chrono::seconds(10));
  CHECK(!refused_ran);
  // No wait at all (--render-wait 0): refused at once, still without running.
  CHECK_THROWS_AS(lane.run([&] { refused_ran = true; return 0; }, std::chrono::milliseconds(0), stays),
                  LaneBusy);
  CHECK(!refused_ran);
  CHECK(lane.in_use() == 1);
  CHECK(lane.waiting() == 0);
  // A caller whose client leaves while it waits gives up without the whole wait.
  std::atomic<bool> left{false};
  std::thread leaver([&] {
    CHECK_THROWS_AS(lane.run([&] { refused_ran = true; return 0; }, std::chrono::seconds(30),
                             [&] { return left.load(); }),
                    RenderAbandoned);
  });
  while (lane.waiting() == 0) std::this_thread::sleep_for(std::chrono::milliseconds(1));
  left = true;
  leaver.join();
  CHECK(!refused_ran);
  // A caller that waits long enough gets the slot once it is given back; never two at once.
  std::thread second([&] { CHECK(lane.run(slow, std::chrono::seconds(30), stays) == 1); });
  while (lane.waiting() == 0) std::this_thread::sleep_for(std::chrono::milliseconds(1));
  release = true;
  first.join();
  second.join();
  CHECK(most == 1);
  CHECK(lane.in_use() == 0);
  lane.stop();
  CHECK_THROWS_AS(lane.run([] { return 0; }, std::chrono::seconds(1), stays), RenderAbandoned);
}

TEST_CASE("work slots: a waiter whose client left gives up at its next poll, others still get slots") {
  WorkSlots slots(1);
  auto held = slots.acquire(std::chrono::milliseconds(10));
  REQUIRE(held);
  std::atomic<bool> left{false};
  std::optional<bool> gave_up;
  const auto t0 = std::chrono::steady_clock::now();
  std::thread waiter([&] {
    gave_up = !slots.acquire(std::chrono::seconds(30), [&] { return left.load(); },
                             std::chrono::milliseconds(5))
                   .has_value();
  });
  while (slots.waiting() == 0) std::this_thread::sleep_for(std::chrono::milliseconds(1));
  left = true;
  waiter.join();
  REQUIRE(gave_up);
  CHECK(*gave_up);
  CHECK(std::chrono::steady_clock::now() - t0 < std::chrono::seconds(10));  // not the 30 s wait
  CHECK(slots.waiting() == 0);
  CHECK(slots.in_use() == 1);
  // A waiter whose client stays gets the slot when it is released, and times out otherwise.
  std::thread second([&] {
    auto lease = slots.acquire(std::chrono::seconds(30), [] { return false; }, std::chrono::milliseconds(5));
    CHECK(lease.has_value());
  });
  while (slots.waiting() == 0) std::this_thread::sleep_for(std::chrono::milliseconds(1));
  std::this_thread::sleep_for(std::chrono::milliseconds(20));  // a few polls
  held.reset();
  second.join();
  CHECK(slots.in_use() == 0);
  auto again = slots.acquire(std::chrono::milliseconds(10));
  CHECK(!slots.acquire(std::chrono::milliseconds(30), [] { return false; }, std::chrono::milliseconds(5)));
  CHECK(slots.waiting() == 0);
}

TEST_CASE("work slots: the after-release hook runs once per release, with the slot free") {
  // The daemon returns a render's freed heap to the system from this hook.
  std::atomic<int> calls{0};
  WorkSlots* self = nullptr;
  std::atomic<int> in_use_seen{-1};
  WorkSlots slots(1, [&] {
    ++calls;
    in_use_seen = self->in_use();  // would deadlock if the hook ran under the lock
  });
  self = &slots;
  {
    auto lease = slots.acquire(std::chrono::milliseconds(10));
    REQUIRE(lease);
    CHECK(calls == 0);
    auto moved = std::move(*lease);
    lease.reset();  // the moved-from lease holds nothing: no release, no call
    CHECK(calls == 0);
  }
  CHECK(calls == 1);
  CHECK(in_use_seen == 0);
  CHECK(slots.acquire(std::chrono::milliseconds(0)).has_value());  // released at once
  CHECK(calls == 2);
}

TEST_CASE("metrics: Prometheus text with counters, gauges and a cumulative histogram") {
  Metrics metrics;
  metrics.count_request("/v1/fits", "POST", 202);
  metrics.count_request("/v1/fits", "POST", 202);
  metrics.observe_fit("succeeded", 0.3);
  metrics.observe_fit("failed", 20.0);
  MetricGauges gauges;
  gauges.queue_depth = 3;
  const std::string text = metrics.render(gauges);
  CHECK(text.find("brdfmap_http_requests_total{route=\"/v1/fits\",method=\"POST\",status=\"202\"} 2") != std::string::npos);
  CHECK(text.find("brdfmap_fits_total{outcome=\"succeeded\"} 1") != std::string::npos);
  CHECK(text.find("brdfmap_fit_duration_seconds_bucket{le=\"0.25\"} 0") != std::string::npos);
  CHECK(text.find("brdfmap_fit_duration_seconds_bucket{le=\"0.5\"} 1") != std::string::npos);
  CHECK(text.find("brdfmap_fit_duration_seconds_bucket{le=\"30\"} 2") != std::string::npos);
  CHECK(text.find("brdfmap_fit_duration_seconds_count 2") != std::string::npos);
  CHECK(text.find("brdfmap_queue_depth 3") != std::string::npos);
  // The shared exports and the upload lane, each with its type.
  gauges.exports_shared = 7;
  gauges.exports_waiting = 2;
  gauges.upload_slots_in_use = 1;
  gauges.upload_slots_waiting = 4;
  const std::string lanes = metrics.render(gauges);
  CHECK(lanes.find("\nbrdfmap_exports_shared_total 7\n") != std::string::npos);
  CHECK(lanes.find("# TYPE brdfmap_exports_shared_total counter\n") != std::string::npos);
  CHECK(lanes.find("\nbrdfmap_exports_waiting 2\n") != std::string::npos);
  CHECK(lanes.find("# TYPE brdfmap_exports_waiting gauge\n") != std::string::npos);
  CHECK(lanes.find("\nbrdfmap_upload_slots_in_use 1\n") != std::string::npos);
  CHECK(lanes.find("# TYPE brdfmap_upload_slots_in_use gauge\n") != std::string::npos);
  CHECK(lanes.find("\nbrdfmap_upload_slots_waiting 4\n") != std::string::npos);
  CHECK(lanes.find("# TYPE brdfmap_upload_slots_waiting gauge\n") != std::string::npos);
}

namespace {
brdfmap::service::JobWithResult finished_job(const std::string& id, brdfmap::service::JobStatus status,
                                             std::optional<std::string> result) {
  brdfmap::service::JobWithResult job;
  job.job.record.id = id;
  job.job.record.status = status;
  job.result_json = std::move(result);
  return job;
}
}  // namespace

TEST_CASE("finished jobs: only finished ones are kept, the least recently used go first, "
          "within the count and the bytes") {
  using brdfmap::service::FinishedJobs;
  using brdfmap::service::JobStatus;
  FinishedJobs kept(3, 1 << 20);
  kept.remember(finished_job("queued", JobStatus::queued, std::nullopt));
  kept.remember(finished_job("running", JobStatus::running, std::nullopt));
  CHECK(kept.size() == 0);
  kept.remember(finished_job("a", JobStatus::succeeded, std::string("{\"a\":1}")));
  kept.remember(finished_job("b", JobStatus::failed, std::string("{}")));
  kept.remember(finished_job("c", JobStatus::cancelled, std::nullopt));
  REQUIRE(kept.size() == 3);
  const auto a = kept.find("a");  // now the most recently used
  REQUIRE(a);
  CHECK(a->job.record.status == JobStatus::succeeded);
  CHECK(a->result_json == std::string("{\"a\":1}"));
  kept.remember(finished_job("d", JobStatus::succeeded, std::string("{}")));
  CHECK(kept.size() == 3);
  CHECK_FALSE(kept.find("b"));  // the least recently used went
  CHECK(kept.find("a"));
  CHECK(kept.find("c"));
  CHECK(kept.find("d"));
  kept.forget("c");
  CHECK_FALSE(kept.find("c"));
  CHECK(kept.size() == 2);
  // Remembered again: the newer copy replaces the older one.
  kept.remember(finished_job("a", JobStatus::succeeded, std::string("{\"a\":2}")));
  CHECK(kept.size() == 2);
  CHECK(kept.find("a")->result_json == std::string("{\"a\":2}"));

  // The bytes: a document above the bound is never kept, and older ones make room for new ones.
  FinishedJobs small(100, 8192);
  small.remember(finished_job("huge", JobStatus::succeeded, std::string(10000, 'x')));
  CHECK(small.size() == 0);
  for (int i = 0; i < 10; ++i) {
    small.remember(finished_job("j" + std::to_string(i), JobStatus::succeeded, std::string(2000, 'x')));
  }
  CHECK(small.size() >= 1);
  CHECK(small.size() < 4);  // about 2 KB each within 8 KB
  CHECK(small.find("j9"));
  CHECK_FALSE(small.find("j0"));
  FinishedJobs none(0, 8192);
  none.remember(finished_job("a", JobStatus::succeeded, std::nullopt));
  CHECK(none.size() == 0);
}
