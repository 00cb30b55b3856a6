// PostgresJobStore against a real PostgreSQL started by the test (PostgresServer): schema
// migrations, idempotency keys, lease-based claiming by concurrent replicas, lost leases,
// write-once results and a database restart. Each TEST_CASE runs in its own process (ctest)
// with its own cluster.
#include <libpq-fe.h>

#include <algorithm>
#include <atomic>
#include <catch2/catch.hpp>
#include <chrono>
#include <map>
#include <set>
#include <thread>

#include "daemon/store/postgres_job_store.h"
#include "store/postgres_server.h"

namespace {

using brdfmap::service::CompleteOutcome;
using brdfmap::service::CreateOutcome;
using brdfmap::service::JobRecord;
using brdfmap::service::JobStatus;
using brdfmap::service::PostgresError;
using brdfmap::service::PostgresJobStore;
using brdfmap::testing::PostgresServer;
using Catch::Matchers::Contains;

JobRecord make_record(const std::string& key = "", const std::string& hash = "hash-a") {
  JobRecord r;
  r.id = brdfmap::service::new_job_id();
  r.source_name = "plastic.csv";
  r.format = "csv";
  r.encoding = "auto";
  r.content_type = "text/csv";
  r.options = {{"model", "student-t"}, {"lobes", "2"}};
  r.idempotency_key = key;
  r.request_hash = hash;
  r.created_at = brdfmap::service::now_rfc3339();
  return r;
}

/// The result of one statement on a separate connection: its first value, or "SQLSTATE xxxxx"
/// when it failed. For checks the store has no operation for.
std::string raw_query(const std::string& conninfo, const std::string& sql) {
  PGconn* conn = PQconnectdb(conninfo.c_str());
  REQUIRE(PQstatus(conn) == CONNECTION_OK);
  PGresult* res = PQexec(conn, sql.c_str());
  std::string out;
  if (PQresultStatus(res) == PGRES_TUPLES_OK && PQntuples(res) > 0) {
    out = PQgetvalue(res, 0, 0);
  } else if (PQresultStatus(res) == PGRES_FATAL_ERROR) {
    const char* state = PQresultErrorField(res, PG_DIAG_SQLSTATE);
    out = std::string("SQLSTATE ") + (state != nullptr ? state : "?");
  }
  PQclear(res);
  PQfinish(conn);
  return out;
}

}  // namespace

TEST_CASE("postgres store: migrations apply once, again idempotently, and from replicas at once",
          "[postgres]") {
  PostgresServer server;
  const int latest = PostgresJobStore::latest_schema_version();
  REQUIRE(latest >= 1);

  server.create_database("once");
  {
    PostgresJobStore store(server.conninfo("once"));
    CHECK(store.schema_version() == latest);
  }
  {
    PostgresJobStore again(server.conninfo("once"));  // a restart of the same replica
    CHECK(again.schema_version() == latest);
  }
  CHECK(raw_query(server.conninfo("once"), "SELECT count(*) FROM schema_migrations") ==
        std::to_string(latest));

  // Four replicas starting on an empty database at the same moment: the advisory lock makes
  // each migration run once; none of them fails.
  server.create_database("together");
  std::atomic<int> failures{0};
  std::atomic<bool> go{false};
  std::vector<std::thread> replicas;
  for (int i = 0; i < 4; ++i) {
    replicas.emplace_back([&] {
      while (!go) std::this_thread::yield();
      try {
        PostgresJobStore store(server.conninfo("together"));
      } catch (const std::exception& e) {
        UNSCOPED_INFO(e.what());
        ++failures;
      }
    });
  }
  go = true;
  for (auto& t : replicas) t.join();
  CHECK(failures == 0);
  CHECK(raw_query(server.conninfo("together"), "SELECT count(*) FROM schema_migrations") ==
        std::to_string(latest));

  // A database migrated by a newer build is refused, not written with older assumptions.
  raw_query(server.conninfo("once"), "INSERT INTO schema_migrations (version, name) VALUES (" +
                                         std::to_string(latest + 1) + ", 'from the future')");
  CHECK_THROWS_WITH(PostgresJobStore(server.conninfo("once")), Contains("newer than this build"));
}

TEST_CASE("postgres store: create, idempotent replay and a conflicting key", "[postgres]") {
  PostgresServer server;
  PostgresJobStore store(server.conninfo());

  static const char kBytes[] = "id,value\n\0\xff\x01 binary bytes\n";  // a NUL and a high byte
  const std::string upload(kBytes, sizeof kBytes - 1);
  const JobRecord first = make_record("key-1", "hash-a");
  const CreateOutcome created = store.create(first, upload);
  REQUIRE(created.kind == CreateOutcome::Kind::created);
  CHECK(created.record.id == first.id);
  CHECK(created.record.status == JobStatus::queued);
  CHECK(created.record.options == first.options);
  CHECK(created.record.created_at == first.created_at);
  CHECK(created.record.idempotency_key == "key-1");
  CHECK(created.record.upload_bytes == upload.size());
  CHECK(store.load_upload(first.id) == upload);
  CHECK_FALSE(store.load_result(first.id).has_value());

  // The same request again (a client retry) under a new id: the first job, nothing stored.
  const CreateOutcome replay = store.create(make_record("key-1", "hash-a"), "ignored");
  CHECK(replay.kind == CreateOutcome::Kind::replayed);
  CHECK(replay.record.id == first.id);

  // The same key for another request: reported distinctly, still nothing stored.
  const CreateOutcome conflict = store.create(make_record("key-1", "hash-b"), "other");
  CHECK(conflict.kind == CreateOutcome::Kind::key_conflict);
  CHECK(conflict.record.id == first.id);
  CHECK(store.list().size() == 1);

  // Without a key every request is a new job.
  CHECK(store.create(make_record(), "a").kind == CreateOutcome::Kind::created);
  CHECK(store.create(make_record(), "b").kind == CreateOutcome::Kind::created);
  CHECK(store.list().size() == 3);

  // Four replicas receiving the same keyed request at once: one job.
  std::atomic<int> created_count{0}, replayed_count{0};
  std::vector<std::thread> replicas;
  for (int i = 0; i < 4; ++i) {
    replicas.emplace_back([&] {
      PostgresJobStore replica(server.conninfo());
      const CreateOutcome out = replica.create(make_record("key-2", "hash-c"), "same");
      if (out.kind == CreateOutcome::Kind::created) ++created_count;
      if (out.kind == CreateOutcome::Kind::replayed) ++replayed_count;
    });
  }
  for (auto& t : replicas) t.join();
  CHECK(created_count == 1);
  CHECK(replayed_count == 3);
  CHECK(store.list().size() == 4);

  // Removing a job frees its key and takes its upload with it.
  CHECK(store.remove(first.id));
  CHECK_FALSE(store.remove(first.id));
  CHECK_FALSE(store.get(first.id).has_value());
  CHECK_FALSE(store.load_upload(first.id).has_value());
  CHECK(store.create(make_record("key-1", "hash-b"), "new").kind == CreateOutcome::Kind::created);
}

namespace {

/// The ids of one list_page() answer and its `more`; {"gone"} when the cursor named no job.
std::pair<std::vector<std::string>, bool> page_ids(PostgresJobStore& store, const std::string& status,
                                                   const std::string& after, std::size_t limit) {
  bool more = false;
  const auto page = store.list_page(status, after, limit, &more);
  if (!page) return {{"gone"}, false};
  std::vector<std::string> ids;
  for (const JobRecord& r : *page) ids.push_back(r.id);
  return {ids, more};
}

using Page = std::pair<std::vector<std::string>, bool>;

}  // namespace

TEST_CASE("postgres store: list pages walk the newest-first index from the cursor", "[postgres]") {
  PostgresServer server;
  PostgresJobStore store(server.conninfo());
  CHECK(page_ids(store, "", "", 10) == Page{{}, false});  // no job at all

  // Seven jobs, three of them created in the same millisecond: newest first by created_at,
  // then by id (both descending), as the embedded store orders them.
  const std::vector<std::string> times{"2026-01-01T00:00:01.000Z", "2026-01-01T00:00:02.000Z",
                                       "2026-01-01T00:00:02.000Z", "2026-01-01T00:00:02.000Z",
                                       "2026-01-01T00:00:03.250Z", "2026-01-01T00:00:04.000Z",
                                       "2026-01-01T00:00:05.999Z"};
  std::vector<std::pair<std::string, std::string>> order;
  for (const std::string& at : times) {
    JobRecord r = make_record();
    r.created_at = at;
    REQUIRE(store.create(r, "u").kind == CreateOutcome::Kind::created);
    order.emplace_back(at, r.id);
  }
  std::sort(order.rbegin(), order.rend());
  std::vector<std::string> all;
  for (const auto& [at, id] : order) all.push_back(id);
  const auto slice = [&](std::size_t from, std::size_t to) {
    return std::vector<std::string>(all.begin() + from, all.begin() + to);
  };

  // Pages of three: full, full, the last one; `more` exactly while jobs follow.
  CHECK(page_ids(store, "", "", 3) == Page{slice(0, 3), true});
  CHECK(page_ids(store, "", all[2], 3) == Page{slice(3, 6), true});
  CHECK(page_ids(store, "", all[5], 3) == Page{slice(6, 7), false});
  // The boundary: exactly `limit` jobs left is a page without more.
  CHECK(page_ids(store, "", "", 7) == Page{all, false});
  CHECK(page_ids(store, "", "", 6) == Page{slice(0, 6), true});
  CHECK(page_ids(store, "", all[3], 3) == Page{slice(4, 7), false});
  // After the oldest: an empty page, not a missing cursor.
  CHECK(page_ids(store, "", all[6], 3) == Page{{}, false});
  // A job deleted between two pages is left out of the next one; nothing else moves.
  REQUIRE(store.remove(all[4]));
  CHECK(page_ids(store, "", all[2], 3) == Page{{all[3], all[5], all[6]}, false});
  // A cursor that names no job (deleted, or never there).
  CHECK(page_ids(store, "", all[4], 3) == Page{{"gone"}, false});
  CHECK(page_ids(store, "", "0123456789abcdef", 3) == Page{{"gone"}, false});
  // A status filter; the cursor marks its place whatever its own status.
  raw_query(server.conninfo(), "UPDATE jobs SET status = 'failed' WHERE id IN ('" + all[1] + "', '" +
                                   all[6] + "')");
  CHECK(page_ids(store, "failed", "", 1) == Page{{all[1]}, true});
  CHECK(page_ids(store, "failed", all[1], 1) == Page{{all[6]}, false});
  CHECK(page_ids(store, "failed", all[3], 5) == Page{{all[6]}, false});
  CHECK(page_ids(store, "queued", all[1], 2) == Page{{all[2], all[3]}, true});
  CHECK(page_ids(store, "succeeded", "", 2) == Page{{}, false});
  // The queue bound of an upload counts queued jobs only, and no further than asked.
  CHECK(store.queued_up_to(100) == 4);
  CHECK(store.queued_up_to(3) == 3);
  CHECK(store.queued_up_to(0) == 0);

  // With thousands of jobs the store's statements walk the index (its scan count grows; the
  // counts of a connection reach pg_stat_user_indexes when it closes).
  raw_query(server.conninfo(),
            "INSERT INTO jobs (id, status, source_name, format, encoding, content_type,"
            " upload_bytes, options, request_hash, created_at) SELECT lpad(to_hex(g), 16, '0'),"
            " 'succeeded', 'x', 'csv', 'auto', 'text/csv', 0, '{}', 'h',"
            " timestamptz '2025-01-01' + g * interval '1 second' FROM generate_series(1, 5000) g");
  raw_query(server.conninfo(), "ANALYZE jobs");
  const auto index_scans = [&] {
    return std::stol(raw_query(server.conninfo(),
                               "SELECT coalesce(sum(idx_scan), 0) FROM pg_stat_user_indexes"
                               " WHERE indexrelname = 'jobs_newest_first'"));
  };
  const long before = index_scans();
  {
    PostgresJobStore reader(server.conninfo());
    CHECK(page_ids(reader, "", "", 100).first.size() == 100);
    const auto [tail, more] = page_ids(reader, "", "0000000000000064", 100);  // the 100th of 5000
    CHECK(tail.size() == 99);
    CHECK(tail.front() == "0000000000000063");
    CHECK_FALSE(more);
  }
  long after = before;
  for (int i = 0; i < 50 && after < before + 2; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
    after = index_scans();
  }
  CHECK(after >= before + 2);
}

TEST_CASE("postgres store: the list index migration finds the index made by hand or makes it",
          "[postgres]") {
  PostgresServer server;
  const int latest = PostgresJobStore::latest_schema_version();
  constexpr int kIndexVersion = 4;
  REQUIRE(latest >= kIndexVersion);
  // Back to the version before the index: its row and every later one (the store applies the
  // migrations above the highest version recorded).
  const std::string before_index =
      "DELETE FROM schema_migrations WHERE version >= " + std::to_string(kIndexVersion);
  const std::string index_exists = "SELECT to_regclass('jobs_newest_first') IS NOT NULL";
  { PostgresJobStore store(server.conninfo()); }
  CHECK(raw_query(server.conninfo(), index_exists) == "t");
  // A database at the version before the index, where an operator already made it (as with
  // CREATE INDEX CONCURRENTLY on a busy table): the migration succeeds and keeps it.
  raw_query(server.conninfo(), before_index);
  {
    PostgresJobStore store(server.conninfo());
    CHECK(store.schema_version() == latest);
  }
  CHECK(raw_query(server.conninfo(), index_exists) == "t");
  // The same database without it: the migration makes it.
  raw_query(server.conninfo(), "DROP INDEX jobs_newest_first");
  raw_query(server.conninfo(), before_index);
  CHECK(raw_query(server.conninfo(), index_exists) == "f");
  {
    PostgresJobStore store(server.conninfo());
    CHECK(store.schema_version() == latest);
  }
  CHECK(raw_query(server.conninfo(), index_exists) == "t");
}

TEST_CASE("postgres store: uploads and results are compressed with lz4 (also after an upgrade)",
          "[postgres]") {
  PostgresServer server;
  // A compressible value above the TOAST threshold (~2 KB), as a CSV upload and a fit.json are.
  std::string csv = "theta_i,phi_i,theta_o,phi_o,r,g,b\n";
  for (int i = 0; csv.size() < 64 * 1024; ++i) csv += std::to_string(i % 90) + ",0,45,180,0.5,0.5,0.5\n";
  const std::string document = "{\"samples\": \"" + std::string(32 * 1024, 'a') + "\"}";
  const auto store_one = [&](PostgresJobStore& store) {
    const JobRecord record = make_record();
    REQUIRE(store.create(record, csv).kind == CreateOutcome::Kind::created);
    REQUIRE(store.claim("replica-a", 30.0).has_value());
    REQUIRE(store.complete(record.id, "replica-a", JobStatus::succeeded, document) ==
            CompleteOutcome::completed);
    CHECK(store.load_upload(record.id) == csv);
    CHECK(store.load_result(record.id) == document);
    return record.id;
  };
  const auto methods = [&](const std::string& id) {
    return raw_query(server.conninfo(), "SELECT pg_column_compression(bytes) FROM job_uploads WHERE job_id = '" +
                                            id + "'") +
           "," +
           raw_query(server.conninfo(),
                     "SELECT pg_column_compression(document) FROM job_results WHERE job_id = '" + id + "'");
  };
  {
    PostgresJobStore store(server.conninfo());
    CHECK(methods(store_one(store)) == "lz4,lz4");
  }
  // A database made by a build before the migration: its rows keep pglz and stay readable,
  // new rows get lz4 once the migration ran.
  std::string old_id;
  {
    PostgresJobStore store(server.conninfo());
    // The columns and the migration record as before the migration (after the constructor,
    // which migrates): rows written as the older build wrote them.
    raw_query(server.conninfo(), "ALTER TABLE job_uploads ALTER COLUMN bytes SET COMPRESSION pglz");
    raw_query(server.conninfo(), "ALTER TABLE job_results ALTER COLUMN document SET COMPRESSION pglz");
    raw_query(server.conninfo(), "DELETE FROM schema_migrations WHERE version >= 5");
    old_id = store_one(store);
  }
  CHECK(methods(old_id) == "pglz,pglz");
  {
    PostgresJobStore store(server.conninfo());
    CHECK(store.schema_version() == PostgresJobStore::latest_schema_version());
    CHECK(store.load_upload(old_id) == csv);
    CHECK(methods(store_one(store)) == "lz4,lz4");
  }
}

TEST_CASE("postgres store: three replicas claim 200 queued jobs, each exactly once", "[postgres]") {
  PostgresServer server;
  PostgresJobStore setup(server.conninfo());
  std::set<std::string> queued;
  for (int i = 0; i < 200; ++i) {
    const JobRecord r = make_record();
    REQUIRE(setup.create(r, "upload " + r.id).kind == CreateOutcome::Kind::created);
    queued.insert(r.id);
  }

  // Each replica its own connection; leases long enough to hold for the whole run, so a
  // second claim of any job would be a broken SKIP LOCKED / lease condition.
  constexpr int kReplicas = 3;
  std::vector<std::vector<std::string>> claimed(kReplicas);
  std::atomic<int> errors{0};
  std::atomic<bool> go{false};
  std::vector<std::thread> replicas;
  for (int i = 0; i < kReplicas; ++i) {
    replicas.emplace_back([&, i] {
      try {
        PostgresJobStore store(server.conninfo());
        const std::string me = "replica-" + std::to_string(i);
        while (!go) std::this_thread::yield();
        while (const auto job = store.claim(me, 60.0)) {
          claimed[static_cast<std::size_t>(i)].push_back(job->id);
          if (job->attempts != 1 || store.lease_owner(job->id) != me ||
              store.load_upload(job->id) != "upload " + job->id ||
              store.complete(job->id, me, JobStatus::succeeded, "{\"by\":\"" + me + "\"}") !=
                  CompleteOutcome::completed) {
            ++errors;
          }
        }
      } catch (const std::exception& e) {
        UNSCOPED_INFO(e.what());
        ++errors;
      }
    });
  }
  go = true;
  for (auto& t : replicas) t.join();
  CHECK(errors == 0);

  std::multiset<std::string> all;
  int sharing = 0;
  for (const auto& mine : claimed) {
    UNSCOPED_INFO("a replica claimed " << mine.size());
    sharing += mine.empty() ? 0 : 1;
    all.insert(mine.begin(), mine.end());
  }
  // The work was shared. Not all three are required: a replica descheduled for the whole run
  // on a busy machine is no failure of the store.
  CHECK(sharing >= 2);
  CHECK(all.size() == 200);
  CHECK(std::set<std::string>(all.begin(), all.end()) == queued);
  for (const JobRecord& r : setup.list()) {
    CHECK(r.status == JobStatus::succeeded);
    CHECK(r.attempts == 1);
    CHECK(setup.load_result(r.id).has_value());
  }
  CHECK_FALSE(setup.claim("late", 60.0).has_value());
}

TEST_CASE(
    "postgres store: a replica that stops heartbeating loses its job, a result is written once",
    "[postgres]") {
  PostgresServer server;
  PostgresJobStore a(server.conninfo());
  PostgresJobStore b(server.conninfo());
  const JobRecord job = make_record();
  REQUIRE(a.create(job, "upload").kind == CreateOutcome::Kind::created);

  const auto taken = a.claim("replica-a", 2.0);
  REQUIRE(taken.has_value());
  CHECK(taken->id == job.id);
  CHECK(taken->status == JobStatus::running);
  CHECK(taken->attempts == 1);
  CHECK_FALSE(b.claim("replica-b", 2.0).has_value());  // the lease holds
  CHECK(a.heartbeat(job.id, "replica-a", 2.0));
  CHECK_FALSE(b.heartbeat(job.id, "replica-b", 2.0));  // not b's lease

  // replica-a stops heartbeating (hung or killed): its lease runs out.
  std::this_thread::sleep_for(std::chrono::milliseconds(2500));
  CHECK_FALSE(a.heartbeat(job.id, "replica-a", 2.0));
  const auto retaken = b.claim("replica-b", 30.0);
  REQUIRE(retaken.has_value());
  CHECK(retaken->id == job.id);
  CHECK(retaken->attempts == 2);
  CHECK(b.lease_owner(job.id) == "replica-b");

  // replica-a wakes up and tries to finish: refused, nothing written.
  CHECK(a.complete(job.id, "replica-a", JobStatus::succeeded, "{\"by\":\"a\"}") ==
        CompleteOutcome::not_lease_owner);
  CHECK_FALSE(a.load_result(job.id).has_value());

  CHECK(b.complete(job.id, "replica-b", JobStatus::succeeded, "{\"by\":\"b\"}") ==
        CompleteOutcome::completed);
  // Second writers, the owner itself or another replica: refused by the results table's key.
  CHECK(b.complete(job.id, "replica-b", JobStatus::failed, "{\"by\":\"b again\"}") ==
        CompleteOutcome::already_completed);
  CHECK(a.complete(job.id, "replica-a", JobStatus::succeeded, "{\"by\":\"a\"}") ==
        CompleteOutcome::already_completed);
  CHECK(a.load_result(job.id) == "{\"by\":\"b\"}");
  const auto finished = a.get(job.id);
  REQUIRE(finished.has_value());
  CHECK(finished->status == JobStatus::succeeded);
  CHECK_FALSE(finished->finished_at.empty());
  CHECK(a.lease_owner(job.id).empty());
  CHECK_FALSE(a.heartbeat(job.id, "replica-b", 1.0));
  CHECK_FALSE(a.claim("replica-a", 1.0).has_value());

  // The database itself refuses a second result row, whoever writes it.
  CHECK(raw_query(server.conninfo(),
                  "INSERT INTO job_results (job_id, status, written_by) "
                  "VALUES ('" +
                      job.id + "', 'succeeded', 'intruder')") == "SQLSTATE 23505");
  CHECK_THROWS_AS(a.complete(job.id, "replica-a", JobStatus::running, std::nullopt),
                  std::invalid_argument);
}

TEST_CASE("postgres store: jobs of a replica that dies are finished by the others, once",
          "[postgres]") {
  PostgresServer server;
  PostgresJobStore setup(server.conninfo());
  for (int i = 0; i < 30; ++i) {
    REQUIRE(setup.create(make_record(), "upload").kind == CreateOutcome::Kind::created);
  }
  constexpr double kLease = 1.5;

  // A replica takes five jobs and dies (its connection closes, it never heartbeats again).
  std::set<std::string> orphaned;
  {
    PostgresJobStore dying(server.conninfo());
    for (int i = 0; i < 5; ++i) orphaned.insert(dying.claim("dying", kLease).value().id);
  }
  // A slow but live replica keeps its one job past the first lease by heartbeating.
  PostgresJobStore keeper(server.conninfo());
  const std::string kept = keeper.claim("keeper", kLease).value().id;
  std::atomic<bool> keep_going{true};
  std::atomic<int> lost_heartbeats{0};
  std::thread heart([&] {
    while (keep_going) {
      if (!keeper.heartbeat(kept, "keeper", kLease)) ++lost_heartbeats;
      std::this_thread::sleep_for(std::chrono::milliseconds(300));
    }
  });

  // Two workers drain the queue until every job has a result, taking over expired leases.
  std::atomic<int> errors{0};
  std::vector<std::thread> workers;
  for (int w = 0; w < 2; ++w) {
    workers.emplace_back([&, w] {
      try {
        PostgresJobStore store(server.conninfo());
        const std::string me = "worker-" + std::to_string(w);
        const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(20);
        while (std::chrono::steady_clock::now() < deadline) {
          if (const auto job = store.claim(me, kLease)) {
            if (job->id == kept) ++errors;  // a heartbeating owner must keep its job
            if (store.complete(job->id, me, JobStatus::succeeded, "{\"by\":\"" + me + "\"}") !=
                CompleteOutcome::completed) {
              ++errors;
            }
            continue;
          }
          int unfinished = 0;
          for (const JobRecord& r : store.list()) {
            unfinished += brdfmap::service::is_finished(r.status) || r.id == kept ? 0 : 1;
          }
          if (unfinished == 0) break;
          std::this_thread::sleep_for(std::chrono::milliseconds(100));
        }
      } catch (const std::exception& e) {
        UNSCOPED_INFO(e.what());
        ++errors;
      }
    });
  }
  for (auto& t : workers) t.join();
  keep_going = false;
  heart.join();
  CHECK(errors == 0);
  CHECK(lost_heartbeats == 0);
  CHECK(keeper.complete(kept, "keeper", JobStatus::succeeded, "{\"by\":\"keeper\"}") ==
        CompleteOutcome::completed);

  for (const JobRecord& r : setup.list()) {
    INFO("job " << r.id);
    CHECK(r.status == JobStatus::succeeded);
    CHECK(r.attempts == (orphaned.count(r.id) != 0 ? 2 : 1));
    const auto doc = setup.load_result(r.id);
    REQUIRE(doc.has_value());
    CHECK(doc->find(r.id == kept ? "keeper" : "worker-") != std::string::npos);
  }
  CHECK(raw_query(server.conninfo(), "SELECT count(*) FROM job_results") == "30");
}

TEST_CASE("postgres store: results survive a database restart and a reconnect", "[postgres]") {
  PostgresServer server;
  PostgresJobStore store(server.conninfo());
  const JobRecord job = make_record("key-r", "hash-r");
  REQUIRE(store.create(job, std::string("\0upload\0", 8)).kind == CreateOutcome::Kind::created);
  REQUIRE(store.claim("replica-a", 30.0).has_value());
  const std::string doc = "{\"model\":\"student-t\",\"residual\":6.1e-6}";
  REQUIRE(store.complete(job.id, "replica-a", JobStatus::succeeded, doc) ==
          CompleteOutcome::completed);

  // While the database is down a new replica cannot start, and says why.
  server.stop();
  CHECK_THROWS_WITH(PostgresJobStore(server.conninfo()), Contains("postgres job store: connect"));
  server.start();

  // The old connection was cut: at most one operation fails, naming itself, then the store
  // reconnects.
  try {
    store.get(job.id);
  } catch (const PostgresError& e) {
    CHECK_THAT(e.what(), Contains("get job '" + job.id + "'"));
  }
  CHECK(store.load_result(job.id) == doc);
  CHECK(store.load_upload(job.id) == std::string("\0upload\0", 8));

  server.restart();
  PostgresJobStore later(server.conninfo());  // a replica started afterwards
  CHECK(later.load_result(job.id) == doc);
  const auto record = later.get(job.id);
  REQUIRE(record.has_value());
  CHECK(record->status == JobStatus::succeeded);
  CHECK(record->idempotency_key == "key-r");
  CHECK(later.create(make_record("key-r", "hash-r"), "x").kind == CreateOutcome::Kind::replayed);
}

TEST_CASE("postgres store: a plot view is written with a succeeded result, or later, and goes with "
          "the job", "[postgres]") {
  PostgresServer server;
  PostgresJobStore store(server.conninfo());
  // Bytes as a plot view has them: NULs and every byte value.
  std::string view("brdfmap-plot-view/1\n\0\x01\x02", 23);
  for (int b = 0; b < 256; ++b) view.push_back(static_cast<char>(b));
  const std::string doc = "{\"model\":\"student-t\"}";

  // With the result, in the same transaction.
  const JobRecord first = make_record();
  REQUIRE(store.create(first, "upload").kind == CreateOutcome::Kind::created);
  REQUIRE(store.claim("replica-a", 30.0).has_value());
  CHECK_FALSE(store.save_plot_view(first.id, view));  // not succeeded yet
  CHECK_FALSE(store.load_plot_view(first.id).has_value());
  REQUIRE(store.complete(first.id, "replica-a", JobStatus::succeeded, doc, "", nullptr, view) ==
          CompleteOutcome::completed);
  CHECK(store.load_plot_view(first.id) == view);
  CHECK_FALSE(store.save_plot_view(first.id, "another"));  // it has one
  CHECK(store.load_plot_view(first.id) == view);

  // A succeeded job stored without one (a small table, or an older build): saved later.
  const JobRecord second = make_record();
  REQUIRE(store.create(second, "upload").kind == CreateOutcome::Kind::created);
  REQUIRE(store.claim("replica-a", 30.0).has_value());
  REQUIRE(store.complete(second.id, "replica-a", JobStatus::succeeded, doc) == CompleteOutcome::completed);
  CHECK_FALSE(store.load_plot_view(second.id).has_value());
  CHECK(store.save_plot_view(second.id, view));
  CHECK(store.load_plot_view(second.id) == view);

  // A failed job never gets one, not even with complete().
  const JobRecord failed = make_record();
  REQUIRE(store.create(failed, "upload").kind == CreateOutcome::Kind::created);
  REQUIRE(store.claim("replica-a", 30.0).has_value());
  REQUIRE(store.complete(failed.id, "replica-a", JobStatus::failed, std::nullopt, "bad", nullptr, view) ==
          CompleteOutcome::completed);
  CHECK_FALSE(store.load_plot_view(failed.id).has_value());
  CHECK_FALSE(store.save_plot_view(failed.id, view));

  // Deleted with the job; a deleted job takes none.
  REQUIRE(store.remove(first.id));
  CHECK_FALSE(store.load_plot_view(first.id).has_value());
  CHECK_FALSE(store.save_plot_view(first.id, view));
  CHECK(raw_query(server.conninfo(), "SELECT count(*) FROM job_plot_views") == "1");
}

TEST_CASE("postgres store: a bad connection string is a clear error", "[postgres]") {
  CHECK_THROWS_WITH(PostgresJobStore("host=/nonexistent-brdfmap-socket-dir dbname=x"),
                    Contains("postgres job store: connect"));
  CHECK_THROWS_WITH(PostgresJobStore("not a connection string"),
                    Contains("postgres job store: connect"));
}

TEST_CASE("postgres store: a frozen database fails each operation within its timeout, then recovers",
          "[postgres]") {
  PostgresServer server;
  PostgresJobStore store(server.conninfo(), std::chrono::milliseconds(400));
  const JobRecord record = make_record();
  REQUIRE(store.create(record, "upload").kind == CreateOutcome::Kind::created);
  server.freeze();  // the server keeps its sockets and answers nothing
  // A statement in flight, the reconnect that follows it, and callers queued behind both: each
  // gives up after about the timeout instead of waiting for TCP (minutes).
  std::vector<std::thread> callers;
  std::atomic<int> failed{0};
  std::atomic<long long> slowest_ms{0};
  for (int i = 0; i < 6; ++i) {
    callers.emplace_back([&] {
      const auto t0 = std::chrono::steady_clock::now();
      try {
        store.get(record.id);
      } catch (const PostgresError&) {
        ++failed;
      }
      const auto ms = std::chrono::duration_cast<std::chrono::milliseconds>(
                          std::chrono::steady_clock::now() - t0)
                          .count();
      if (ms > slowest_ms) slowest_ms = ms;
    });
  }
  for (auto& c : callers) c.join();
  INFO("slowest caller " << slowest_ms << " ms");
  CHECK(failed == 6);
  CHECK(slowest_ms < 1500);
  server.thaw();
  // Back at the first operation after the quiet period.
  std::this_thread::sleep_for(std::chrono::milliseconds(500));
  std::optional<JobRecord> back;
  for (int attempt = 0; attempt < 20 && !back; ++attempt) {
    try {
      back = store.get(record.id);
    } catch (const PostgresError&) {
      std::this_thread::sleep_for(std::chrono::milliseconds(200));
    }
  }
  REQUIRE(back);
  CHECK(back->id == record.id);
}
