#include "daemon/store/postgres_job_store.h"

#include <libpq-fe.h>

#include <poll.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <chrono>
#include <cstdlib>
#include <functional>
#include <unordered_map>

namespace brdfmap::service {
namespace {

// The key of the advisory lock that serialises migrations across replicas ("brdfmap" in ASCII).
constexpr const char* kMigrationLockKey = "27710323258384752";

struct Migration {
  int version;
  const char* name;
  std::vector<const char*> statements;
};

// Append only: a released migration is never edited, a change is a new version.
const std::vector<Migration>& migrations() {
  static const std::vector<Migration> all = {
      {1,
       "jobs, uploads, results and idempotency keys",
       {R"sql(CREATE TABLE jobs (
             id text PRIMARY KEY,
             status text NOT NULL
               CHECK (status IN ('queued', 'running', 'succeeded', 'failed', 'cancelled')),
             source_name text NOT NULL,
             format text NOT NULL,
             encoding text NOT NULL,
             content_type text NOT NULL,
             upload_bytes bigint NOT NULL CHECK (upload_bytes >= 0),
             options jsonb NOT NULL,
             request_hash text NOT NULL,
             created_at timestamptz NOT NULL,
             started_at timestamptz,
             finished_at timestamptz,
             duration_seconds double precision NOT NULL DEFAULT 0,
             attempts integer NOT NULL DEFAULT 0,
             error text NOT NULL DEFAULT '',
             lease_owner text,
             lease_expires_at timestamptz,
             -- A lease exists exactly while the job runs.
             CHECK ((status = 'running') = (lease_owner IS NOT NULL AND lease_expires_at IS NOT NULL))
           ))sql",
        R"sql(CREATE TABLE job_uploads (
             job_id text PRIMARY KEY REFERENCES jobs (id) ON DELETE CASCADE,
             bytes bytea NOT NULL
           ))sql",
        // The primary key is what makes a result write-once.
        R"sql(CREATE TABLE job_results (
             job_id text PRIMARY KEY REFERENCES jobs (id) ON DELETE CASCADE,
             status text NOT NULL CHECK (status IN ('succeeded', 'failed', 'cancelled')),
             document text,
             written_by text NOT NULL,
             written_at timestamptz NOT NULL DEFAULT now()
           ))sql",
        // Deferred so that create() can reserve the key before the job row exists.
        R"sql(CREATE TABLE idempotency_keys (
             key text PRIMARY KEY,
             job_id text NOT NULL UNIQUE
               REFERENCES jobs (id) ON DELETE CASCADE DEFERRABLE INITIALLY DEFERRED,
             request_hash text NOT NULL,
             created_at timestamptz NOT NULL DEFAULT now()
           ))sql"}},
      {2, "claim order index", {R"sql(CREATE INDEX jobs_claimable ON jobs (created_at, id)
             WHERE status IN ('queued', 'running'))sql"}},
      // A DELETE answered by one replica while another runs the fit: the owner learns it at
      // its next lease renewal.
      {3, "cancellation requests",
       {"ALTER TABLE jobs ADD COLUMN cancel_requested boolean NOT NULL DEFAULT false"}},
      // GET /v1/fits walks this index backwards from the cursor (list_page()). IF NOT EXISTS:
      // an operator may have made it by hand (CREATE INDEX CONCURRENTLY on a busy table).
      {4, "list order index",
       {"CREATE INDEX IF NOT EXISTS jobs_newest_first ON jobs (created_at, id)"}},
      // Why: PostgreSQL compresses a value above ~2 KB with pglz by default, about ten times
      // slower than lz4; under the 64-client mix pglz_compress of the uploads was half of the
      // database's CPU, taken from the requests waiting for it. New rows only (nothing is
      // rewritten); a server built without lz4 (or older than 14, where the syntax does not
      // exist) keeps pglz and says so in a notice.
      {5, "lz4 compression of uploads and results",
       {R"sql(DO $$
           BEGIN
             EXECUTE 'ALTER TABLE job_uploads ALTER COLUMN bytes SET COMPRESSION lz4';
             EXECUTE 'ALTER TABLE job_results ALTER COLUMN document SET COMPRESSION lz4';
           EXCEPTION WHEN feature_not_supported OR syntax_error THEN
             RAISE NOTICE 'lz4 is not available: uploads and results stay compressed with pglz';
           END
           $$)sql"}},
      // What the plots draw of a large measured table (fit_backend.h stored_plot_view), so that
      // a replica that did not run the fit, or restarted since, draws its plots without parsing
      // the upload. IF NOT EXISTS: a database taken back to an earlier version keeps it.
      {6, "plot views",
       {R"sql(CREATE TABLE IF NOT EXISTS job_plot_views (
             job_id text PRIMARY KEY REFERENCES jobs (id) ON DELETE CASCADE,
             bytes bytea NOT NULL
           ))sql"}},
  };
  return all;
}

// Timestamps leave the database as RFC 3339 UTC with milliseconds, like now_rfc3339().
#define BRDFMAP_TS(col) \
  "coalesce(to_char(" col " AT TIME ZONE 'UTC', 'YYYY-MM-DD\"T\"HH24:MI:SS.MS\"Z\"'), '')"

// The columns of a JobRecord, in the order row_to_record() reads them.
constexpr const char* kRecordColumns =
    "jobs.id, jobs.status, jobs.source_name, jobs.format, jobs.encoding, jobs.content_type, "
    "jobs.upload_bytes, jobs.options::text, jobs.request_hash, " BRDFMAP_TS("jobs.created_at") ", "
    BRDFMAP_TS("jobs.started_at") ", " BRDFMAP_TS("jobs.finished_at") ", "
    "jobs.duration_seconds, jobs.attempts, jobs.error, "
    "coalesce((SELECT k.key FROM idempotency_keys k WHERE k.job_id = jobs.id), '')";

#undef BRDFMAP_TS

constexpr const char* kSqlStateUniqueViolation = "23505";
constexpr const char* kSqlStateForeignKeyViolation = "23503";

using ResultPtr = std::unique_ptr<PGresult, decltype(&PQclear)>;

/// One statement parameter: NULL when it has no value; `binary` for bytea. An upload is
/// referred to, not copied (it may be tens of megabytes); it outlives the statement.
struct Param {
  std::optional<std::string> value;
  const std::string* view = nullptr;
  bool binary = false;
  const std::string* data() const { return view != nullptr ? view : (value ? &*value : nullptr); }
};
Param text(std::string v) { return Param{std::move(v), nullptr, false}; }
Param bytes(const std::string& v) { return Param{std::nullopt, &v, true}; }
Param null_param() { return Param{}; }

std::string field(const PGresult* res, int row, int col) {
  if (PQgetisnull(res, row, col)) return {};
  return std::string(PQgetvalue(res, row, col),
                     static_cast<std::size_t>(PQgetlength(res, row, col)));
}

JobRecord row_to_record(const PGresult* res, int row) {
  JobRecord r;
  r.id = field(res, row, 0);
  r.status = parse_job_status(field(res, row, 1));
  r.source_name = field(res, row, 2);
  r.format = field(res, row, 3);
  r.encoding = field(res, row, 4);
  r.content_type = field(res, row, 5);
  r.upload_bytes = std::stoull(field(res, row, 6));
  const nlohmann::json options = nlohmann::json::parse(field(res, row, 7));
  for (const auto& [key, value] : options.items()) r.options[key] = value.get<std::string>();
  r.request_hash = field(res, row, 8);
  r.created_at = field(res, row, 9);
  r.started_at = field(res, row, 10);
  r.finished_at = field(res, row, 11);
  r.duration_seconds = std::strtod(field(res, row, 12).c_str(), nullptr);
  r.attempts = std::stoi(field(res, row, 13));
  r.error = field(res, row, 14);
  r.idempotency_key = field(res, row, 15);
  return r;
}

std::string seconds_text(double seconds) {
  if (!(seconds > 0.0)) throw std::invalid_argument("lease_seconds must be positive");
  return std::to_string(seconds);
}

}  // namespace

PostgresError::PostgresError(const std::string& operation, const std::string& message,
                             std::string sqlstate)
    : std::runtime_error("postgres job store: " + operation + ": " + message +
                         (sqlstate.empty() ? "" : " (SQLSTATE " + sqlstate + ")")),
      sqlstate_(std::move(sqlstate)) {}

const char* to_string(CompleteOutcome outcome) {
  switch (outcome) {
    case CompleteOutcome::completed:
      return "completed";
    case CompleteOutcome::already_completed:
      return "already completed";
    case CompleteOutcome::not_lease_owner:
      return "not the lease owner";
  }
  return "unknown";
}

/// The libpq connection and the statement helpers; callers hold PostgresJobStore::mutex_.
/// Nothing here waits for the server longer than `timeout` without progress: the connection is
/// made and every statement runs through libpq's non-blocking calls and poll(2), so a database
/// that stops answering (frozen, a network partition) fails the operation with PostgresError
/// after `timeout` instead of holding the caller (an HTTP thread) until TCP gives up. A
/// connection given up on in the middle of a statement is closed (its state is unknown) and
/// made anew by the next operation.
struct PostgresJobStore::Connection {
  PGconn* conn = nullptr;
  std::string conninfo;
  std::chrono::milliseconds timeout;
  /// The statements prepared on this connection (its session): SQL text -> statement name.
  std::unordered_map<std::string, std::string> prepared;
  /// Until when (steady clock, ns) operations fail at once: the database did not answer
  /// within `timeout` just now, and callers queued behind it need not wait to learn so.
  std::atomic<long long> quiet_until{0};

  Connection(std::string info, std::chrono::milliseconds wait)
      : conninfo(std::move(info)), timeout(wait) {
    connect("connect");
  }
  ~Connection() { close(); }

  void close() {
    if (conn != nullptr) PQfinish(conn);
    conn = nullptr;
    prepared.clear();  // a new connection is a new session, without them
  }

  static std::string trimmed(const char* message) {
    std::string text = message != nullptr ? message : "";
    while (!text.empty() && (text.back() == '\n' || text.back() == ' ')) text.pop_back();
    return text.empty() ? "unknown error" : text;
  }

  static long long now_ns() {
    return std::chrono::duration_cast<std::chrono::nanoseconds>(
               std::chrono::steady_clock::now().time_since_epoch())
        .count();
  }

  std::string no_answer() {
    quiet_until = now_ns() + std::chrono::duration_cast<std::chrono::nanoseconds>(timeout).count();
    return "the database did not answer within " + std::to_string(timeout.count()) + " ms";
  }

  /// Waits until the socket is readable (or writable); false when `timeout` passed first.
  bool wait_socket(bool for_write) const {
    pollfd p{PQsocket(conn), static_cast<short>(for_write ? POLLOUT : POLLIN), 0};
    if (p.fd < 0) return false;
    for (;;) {
      const int r = ::poll(&p, 1, static_cast<int>(timeout.count()));
      if (r > 0) return true;
      if (r == 0) return false;
      if (errno != EINTR) return false;
    }
  }

  /// Connects without blocking. The server-side statement_timeout (30 s) and connect_timeout
  /// are defaults the connection string may override.
  void connect(const std::string& operation) {
    close();
    const char* keywords[] = {"connect_timeout", "options", "dbname", nullptr};
    const char* values[] = {"5", "-c statement_timeout=30000", conninfo.c_str(), nullptr};
    conn = PQconnectStartParams(keywords, values, 1);
    if (conn == nullptr) throw PostgresError(operation, "out of memory", "");
    if (PQstatus(conn) == CONNECTION_BAD) fail_connect(operation, trimmed(PQerrorMessage(conn)));
    PostgresPollingStatusType state = PGRES_POLLING_WRITING;
    while (state != PGRES_POLLING_OK) {
      if (state == PGRES_POLLING_FAILED) fail_connect(operation, trimmed(PQerrorMessage(conn)));
      if (!wait_socket(state == PGRES_POLLING_WRITING)) fail_connect(operation, no_answer());
      state = PQconnectPoll(conn);
    }
    if (PQsetnonblocking(conn, 1) != 0) fail_connect(operation, trimmed(PQerrorMessage(conn)));
  }

  [[noreturn]] void fail_connect(const std::string& operation, const std::string& message) {
    close();
    throw PostgresError(operation, message, "");
  }

  /// A connection the server dropped (restart, failover) or one given up on is made anew here,
  /// before an operation starts, never in the middle of one.
  void ensure_connected(const std::string& operation) {
    if (conn != nullptr && PQstatus(conn) == CONNECTION_OK) return;
    connect(operation + " (reconnect)");
  }

  [[noreturn]] void fail_statement(const std::string& operation, const std::string& message) {
    close();
    throw PostgresError(operation, message, "");
  }

  /// Sends what libpq has buffered and collects the statement's result, within the timeout.
  ResultPtr finish_statement(const std::string& operation) {
    for (;;) {
      const int flushed = PQflush(conn);
      if (flushed == 0) break;
      if (flushed < 0) fail_statement(operation, trimmed(PQerrorMessage(conn)));
      // Writable means more can be sent; readable means the server answered (an error early).
      if (!wait_socket(true)) fail_statement(operation, no_answer());
      if (PQconsumeInput(conn) == 0) fail_statement(operation, trimmed(PQerrorMessage(conn)));
    }
    ResultPtr last(nullptr, &PQclear);
    for (;;) {
      while (PQisBusy(conn)) {
        if (!wait_socket(false)) fail_statement(operation, no_answer());
        if (PQconsumeInput(conn) == 0) fail_statement(operation, trimmed(PQerrorMessage(conn)));
      }
      PGresult* next = PQgetResult(conn);
      if (next == nullptr) break;
      last.reset(next);
    }
    if (!last) fail_statement(operation, trimmed(PQerrorMessage(conn)));
    return last;
  }

  /// Prepares `sql` on this session the first time it runs here: its name, or "" when
  /// `prepare` is false (migrations and transaction control, run as they are).
  std::string statement_name(const std::string& operation, const char* sql, int n_params,
                             bool prepare) {
    if (!prepare) return {};
    const auto found = prepared.find(sql);
    if (found != prepared.end()) return found->second;
    const std::string name = "brdfmap_" + std::to_string(prepared.size() + 1);
    if (PQsendPrepare(conn, name.c_str(), sql, n_params, nullptr) == 0) {
      fail_statement(operation, trimmed(PQerrorMessage(conn)));
    }
    const ResultPtr res = finish_statement(operation);
    if (PQresultStatus(res.get()) != PGRES_COMMAND_OK) {
      const char* state = PQresultErrorField(res.get(), PG_DIAG_SQLSTATE);
      throw PostgresError(operation, trimmed(PQresultErrorMessage(res.get())),
                          state != nullptr ? state : "");
    }
    prepared.emplace(sql, name);
    return name;
  }

  /// Runs one parameterised statement. Throws PostgresError unless the server answered with
  /// a result; `binary_result` asks for the columns in binary (bytea without escaping).
  /// Why prepared (`prepare`, the default): the server parses and plans a statement once per
  /// connection instead of at every run (about a fifth of its CPU under the 64-client mix);
  /// the answers are the same.
  ResultPtr exec(const std::string& operation, const char* sql, const std::vector<Param>& params,
                 bool binary_result = false, bool prepare = true) {
    std::vector<const char*> values;
    std::vector<int> lengths, formats;
    for (const Param& p : params) {
      const std::string* data = p.data();
      // PostgreSQL's limit for one field; libpq's lengths are int.
      if (data != nullptr && data->size() >= (std::size_t{1} << 30)) {
        throw PostgresError(operation,
                            "a value of " + std::to_string(data->size()) +
                                " bytes exceeds PostgreSQL's 1 GiB field limit",
                            "");
      }
      values.push_back(data != nullptr ? data->data() : nullptr);
      lengths.push_back(data != nullptr ? static_cast<int>(data->size()) : 0);
      formats.push_back(p.binary ? 1 : 0);
    }
    if (conn == nullptr) throw PostgresError(operation, "not connected", "");
    const int n = static_cast<int>(params.size());
    const std::string name = statement_name(operation, sql, n, prepare);
    const int sent =
        name.empty() ? PQsendQueryParams(conn, sql, n, nullptr, values.data(), lengths.data(),
                                         formats.data(), binary_result ? 1 : 0)
                     : PQsendQueryPrepared(conn, name.c_str(), n, values.data(), lengths.data(),
                                           formats.data(), binary_result ? 1 : 0);
    if (sent == 0) fail_statement(operation, trimmed(PQerrorMessage(conn)));
    ResultPtr res = finish_statement(operation);
    const ExecStatusType status = PQresultStatus(res.get());
    if (status != PGRES_COMMAND_OK && status != PGRES_TUPLES_OK) {
      const char* state = PQresultErrorField(res.get(), PG_DIAG_SQLSTATE);
      throw PostgresError(operation, trimmed(PQresultErrorMessage(res.get())),
                          state != nullptr ? state : "");
    }
    return res;
  }

  /// Runs `body` in a transaction; rolls back when it throws or returns false.
  bool transaction(const std::string& operation, const std::function<bool()>& body) {
    exec(operation + " (begin)", "BEGIN", {}, false, false);
    bool commit = false;
    try {
      commit = body();
    } catch (...) {
      rollback();
      throw;
    }
    if (!commit) {
      rollback();
      return false;
    }
    exec(operation + " (commit)", "COMMIT", {}, false, false);
    return true;
  }

  void rollback() {
    // Best effort: when the connection is gone the server has rolled back already.
    if (conn == nullptr || PQstatus(conn) != CONNECTION_OK) return;
    try {
      exec("rollback", "ROLLBACK", {}, false, false);
    } catch (const PostgresError&) {
      // the connection was closed: the server rolls back itself
    }
  }
};

PostgresJobStore::PostgresJobStore(const std::string& conninfo, std::chrono::milliseconds timeout)
    : timeout_(timeout), conn_(std::make_unique<Connection>(conninfo, timeout)) {
  migrate();
}

std::unique_lock<std::timed_mutex> PostgresJobStore::acquire() {
  // Waits in short steps: when the holder finds the database silent, the waiters learn it at
  // once instead of each waiting out its own timeout.
  const auto give_up = std::chrono::steady_clock::now() + timeout_;
  std::unique_lock<std::timed_mutex> lock(mutex_, std::defer_lock);
  for (;;) {
    if (Connection::now_ns() < conn_->quiet_until.load()) {
      throw PostgresError("wait for the database", "it did not answer within " +
                          std::to_string(timeout_.count()) + " ms a moment ago", "");
    }
    if (lock.owns_lock()) return lock;
    if (std::chrono::steady_clock::now() >= give_up) {
      throw PostgresError("wait for the database connection",
                          "busy for more than " + std::to_string(timeout_.count()) + " ms", "");
    }
    (void)lock.try_lock_for(std::chrono::milliseconds(20));
  }
}

PostgresJobStore::~PostgresJobStore() = default;

int PostgresJobStore::latest_schema_version() { return migrations().back().version; }

void PostgresJobStore::migrate() {
  const auto lock = acquire();
  for (const Migration& m : migrations()) {
    const std::string op = "migration " + std::to_string(m.version) + " (" + m.name + ")";
    conn_->transaction(op, [&] {
      // The lock is held until this transaction ends: a replica starting at the same moment
      // waits here and then finds the migration recorded.
      conn_->exec(op, "SELECT pg_advisory_xact_lock($1::bigint)", {text(kMigrationLockKey)}, false, false);
      // Checked first rather than CREATE TABLE IF NOT EXISTS, which logs a notice every start.
      const ResultPtr exists =
          conn_->exec(op, "SELECT to_regclass('schema_migrations') IS NOT NULL", {}, false, false);
      if (field(exists.get(), 0, 0) != "t") {
        conn_->exec(op,
                    "CREATE TABLE schema_migrations ("
                    " version integer PRIMARY KEY,"
                    " name text NOT NULL,"
                    " applied_at timestamptz NOT NULL DEFAULT now())",
                    {}, false, false);
      }
      const ResultPtr current =
          conn_->exec(op, "SELECT coalesce(max(version), 0) FROM schema_migrations", {}, false, false);
      const int applied = std::stoi(field(current.get(), 0, 0));
      if (applied > latest_schema_version()) {
        throw PostgresError(op,
                            "the database schema is at version " + std::to_string(applied) +
                                ", newer than this build's " +
                                std::to_string(latest_schema_version()),
                            "");
      }
      if (applied >= m.version) return false;  // nothing to do: roll back the empty transaction
      for (const char* statement : m.statements) conn_->exec(op, statement, {}, false, false);
      conn_->exec(op, "INSERT INTO schema_migrations (version, name) VALUES ($1::integer, $2)",
                  {text(std::to_string(m.version)), text(m.name)}, false, false);
      return true;
    });
  }
}

int PostgresJobStore::schema_version() {
  const auto lock = acquire();
  conn_->ensure_connected("schema version");
  const ResultPtr res =
      conn_->exec("schema version", "SELECT coalesce(max(version), 0) FROM schema_migrations", {});
  return std::stoi(field(res.get(), 0, 0));
}

CreateOutcome PostgresJobStore::create(const JobRecord& record, const std::string& upload) {
  const std::string op = "create job '" + record.id + "'";
  const auto lock = acquire();
  conn_->ensure_connected(op);
  // Two attempts: the job owning a replayed key may be deleted between the two transactions.
  for (int attempt = 0; attempt < 2; ++attempt) {
    const bool created = conn_->transaction(op, [&] {
      if (!record.idempotency_key.empty()) {
        // Waits for a concurrent creator of the same key to finish, then reserves it or not.
        const ResultPtr reserved = conn_->exec(
            op,
            "INSERT INTO idempotency_keys (key, job_id, request_hash) VALUES ($1, $2, $3) "
            "ON CONFLICT (key) DO NOTHING RETURNING job_id",
            {text(record.idempotency_key), text(record.id), text(record.request_hash)});
        if (PQntuples(reserved.get()) == 0) return false;
      }
      conn_->exec(op,
                  "INSERT INTO jobs (id, status, source_name, format, encoding, content_type,"
                  " upload_bytes, options, request_hash, created_at)"
                  " VALUES ($1, 'queued', $2, $3, $4, $5, $6::bigint, $7::jsonb, $8,"
                  " date_trunc('milliseconds', coalesce(nullif($9, '')::timestamptz, now())))",
                  {text(record.id), text(record.source_name), text(record.format),
                   text(record.encoding), text(record.content_type),
                   text(std::to_string(upload.size())), text(nlohmann::json(record.options).dump()),
                   text(record.request_hash), text(record.created_at)});
      conn_->exec(op, "INSERT INTO job_uploads (job_id, bytes) VALUES ($1, $2::bytea)",
                  {text(record.id), bytes(upload)});
      return true;
    });
    if (created) {
      const ResultPtr res = conn_->exec(
          op, (std::string("SELECT ") + kRecordColumns + " FROM jobs WHERE id = $1").c_str(),
          {text(record.id)});
      return CreateOutcome{CreateOutcome::Kind::created, row_to_record(res.get(), 0)};
    }
    const ResultPtr existing = conn_->exec(op,
                                           (std::string("SELECT ") + kRecordColumns +
                                            ", k.request_hash FROM idempotency_keys k JOIN jobs ON "
                                            "jobs.id = k.job_id WHERE k.key = $1")
                                               .c_str(),
                                           {text(record.idempotency_key)});
    if (PQntuples(existing.get()) == 0) continue;
    const bool same = field(existing.get(), 0, 16) == record.request_hash;
    return CreateOutcome{same ? CreateOutcome::Kind::replayed : CreateOutcome::Kind::key_conflict,
                         row_to_record(existing.get(), 0)};
  }
  throw PostgresError(
      op,
      "idempotency key '" + record.idempotency_key + "' is being created and deleted concurrently",
      "");
}

std::optional<JobRecord> PostgresJobStore::claim(const std::string& replica_id,
                                                 double lease_seconds) {
  const std::string op = "claim for replica '" + replica_id + "'";
  const auto lock = acquire();
  conn_->ensure_connected(op);
  // One statement, one transaction: the row lock taken by FOR UPDATE is held until the UPDATE
  // commits, and SKIP LOCKED lets a concurrent claimer move on to the next job instead of
  // waiting for this one.
  const std::string sql =
      std::string(
          "UPDATE jobs SET status = 'running', lease_owner = $1,"
          " lease_expires_at = now() + make_interval(secs => $2::double precision),"
          " attempts = attempts + 1, started_at = now(), finished_at = NULL, error = ''"
          " WHERE id = (SELECT id FROM jobs"
          "   WHERE status = 'queued' OR (status = 'running' AND lease_expires_at < now())"
          "   ORDER BY created_at, id FOR UPDATE SKIP LOCKED LIMIT 1)"
          " RETURNING ") +
      kRecordColumns;
  const ResultPtr res =
      conn_->exec(op, sql.c_str(), {text(replica_id), text(seconds_text(lease_seconds))});
  if (PQntuples(res.get()) == 0) return std::nullopt;
  return row_to_record(res.get(), 0);
}

bool PostgresJobStore::heartbeat(const std::string& id, const std::string& replica_id,
                                 double lease_seconds) {
  return renew(id, replica_id, lease_seconds).has_value();
}

std::optional<bool> PostgresJobStore::renew(const std::string& id, const std::string& replica_id,
                                            double lease_seconds) {
  const std::string op = "renewal of job '" + id + "' by replica '" + replica_id + "'";
  const auto lock = acquire();
  conn_->ensure_connected(op);
  // An expired lease is lost even before another replica claims the job: the owner learns
  // it at the next renewal instead of racing the claimer.
  const ResultPtr res = conn_->exec(
      op,
      "UPDATE jobs SET lease_expires_at = now() + make_interval(secs => $3::double precision)"
      " WHERE id = $1 AND status = 'running' AND lease_owner = $2 AND lease_expires_at >= now()"
      " RETURNING cancel_requested",
      {text(id), text(replica_id), text(seconds_text(lease_seconds))});
  if (PQntuples(res.get()) == 0) return std::nullopt;
  return field(res.get(), 0, 0) == "t";
}

bool PostgresJobStore::release(const std::string& id, const std::string& replica_id) {
  const std::string op = "release of job '" + id + "' by replica '" + replica_id + "'";
  const auto lock = acquire();
  conn_->ensure_connected(op);
  const ResultPtr res = conn_->exec(
      op,
      "UPDATE jobs SET status = 'queued', lease_owner = NULL, lease_expires_at = NULL,"
      " started_at = NULL WHERE id = $1 AND status = 'running' AND lease_owner = $2",
      {text(id), text(replica_id)});
  return std::string(PQcmdTuples(res.get())) == "1";
}

CancelOutcome PostgresJobStore::cancel(const std::string& id, const std::string& replica_id,
                                       const std::string& error) {
  const std::string op = "cancel job '" + id + "' by replica '" + replica_id + "'";
  const auto lock = acquire();
  conn_->ensure_connected(op);
  CancelOutcome outcome = CancelOutcome::not_found;
  conn_->transaction(op, [&] {
    // The row lock orders this against a claim (SKIP LOCKED passes it by) and a complete().
    const ResultPtr row =
        conn_->exec(op, "SELECT status FROM jobs WHERE id = $1 FOR UPDATE", {text(id)});
    if (PQntuples(row.get()) == 0) return false;
    const JobStatus status = parse_job_status(field(row.get(), 0, 0));
    if (is_finished(status)) {
      outcome = CancelOutcome::finished;
      return false;
    }
    if (status == JobStatus::running) {
      conn_->exec(op, "UPDATE jobs SET cancel_requested = true WHERE id = $1", {text(id)});
      outcome = CancelOutcome::requested;
      return true;
    }
    conn_->exec(op,
                "INSERT INTO job_results (job_id, status, document, written_by)"
                " VALUES ($1, 'cancelled', NULL, $2)",
                {text(id), text(replica_id)});
    conn_->exec(op,
                "UPDATE jobs SET status = 'cancelled', finished_at = now(), error = $2,"
                " cancel_requested = true WHERE id = $1",
                {text(id), text(error)});
    outcome = CancelOutcome::cancelled;
    return true;
  });
  return outcome;
}

void PostgresJobStore::ping() {
  const auto lock = acquire();
  conn_->ensure_connected("ping");
  conn_->exec("ping", "SELECT 1", {});
}

PostgresJobStore::Counts PostgresJobStore::counts() {
  const auto lock = acquire();
  conn_->ensure_connected("count jobs");
  const ResultPtr res = conn_->exec(
      "count jobs",
      "SELECT count(*) FILTER (WHERE status = 'queued'), count(*) FILTER (WHERE status = "
      "'running'), count(*) FROM jobs",
      {});
  return Counts{std::stoull(field(res.get(), 0, 0)), std::stoull(field(res.get(), 0, 1)),
                std::stoull(field(res.get(), 0, 2))};
}

std::size_t PostgresJobStore::queued_up_to(std::size_t cap) {
  const auto lock = acquire();
  conn_->ensure_connected("count queued jobs");
  const ResultPtr res = conn_->exec(
      "count queued jobs",
      "SELECT count(*) FROM (SELECT 1 FROM jobs WHERE status = 'queued' LIMIT $1::bigint) AS q",
      {text(std::to_string(cap))});
  return std::stoull(field(res.get(), 0, 0));
}

CompleteOutcome PostgresJobStore::complete(const std::string& id, const std::string& replica_id,
                                           JobStatus status,
                                           const std::optional<std::string>& result_json,
                                           const std::string& error, JobStatus* written_status,
                                           const std::string& plot_view) {
  if (!is_finished(status)) {
    throw std::invalid_argument(std::string("complete() needs a final status, got ") +
                                to_string(status));
  }
  const std::string op = "complete job '" + id + "' by replica '" + replica_id + "'";
  const auto lock = acquire();
  conn_->ensure_connected(op);
  CompleteOutcome outcome = CompleteOutcome::completed;
  conn_->transaction(op, [&] {
    // Why first, under the row lock: a DELETE (cancel()) answered "cancelled" while the fit
    // ran must not be contradicted by a result written afterwards; cancel() takes the same
    // lock, so one of the two comes first.
    JobStatus final_status = status;
    std::optional<std::string> document = result_json;
    std::string final_error = error;
    const ResultPtr flag = conn_->exec(
        op, "SELECT status, cancel_requested FROM jobs WHERE id = $1 FOR UPDATE", {text(id)});
    if (PQntuples(flag.get()) == 1 && field(flag.get(), 0, 0) == "running" &&
        field(flag.get(), 0, 1) == "t" && status != JobStatus::cancelled) {
      final_status = JobStatus::cancelled;
      document.reset();
      final_error = "cancelled by DELETE while running";
    }
    if (written_status) *written_status = final_status;
    try {
      conn_->exec(op,
                  "INSERT INTO job_results (job_id, status, document, written_by)"
                  " VALUES ($1, $2, $3, $4)",
                  {text(id), text(to_string(final_status)),
                   document ? text(*document) : null_param(), text(replica_id)});
    } catch (const PostgresError& e) {
      if (e.sqlstate() == kSqlStateUniqueViolation) {
        outcome = CompleteOutcome::already_completed;
        return false;
      }
      if (e.sqlstate() == kSqlStateForeignKeyViolation) {  // the job was deleted
        outcome = CompleteOutcome::not_lease_owner;
        return false;
      }
      throw;
    }
    const ResultPtr updated =
        conn_->exec(op,
                    "UPDATE jobs SET status = $2, finished_at = now(),"
                    " duration_seconds = greatest(0, extract(epoch FROM now() - started_at)),"
                    " error = $4, lease_owner = NULL, lease_expires_at = NULL"
                    " WHERE id = $1 AND status = 'running' AND lease_owner = $3",
                    {text(id), text(to_string(final_status)), text(replica_id), text(final_error)});
    if (std::string(PQcmdTuples(updated.get())) != "1") {
      outcome = CompleteOutcome::not_lease_owner;
      return false;
    }
    // In the same transaction: a succeeded job's result and its plot view are there together.
    if (final_status == JobStatus::succeeded && !plot_view.empty()) {
      conn_->exec(op,
                  "INSERT INTO job_plot_views (job_id, bytes) VALUES ($1, $2::bytea)"
                  " ON CONFLICT (job_id) DO NOTHING",
                  {text(id), bytes(plot_view)});
    }
    return true;
  });
  return outcome;
}

std::optional<std::string> PostgresJobStore::load_plot_view(const std::string& id) {
  const std::string op = "load plot view of job '" + id + "'";
  const auto lock = acquire();
  conn_->ensure_connected(op);
  const ResultPtr res =
      conn_->exec(op, "SELECT bytes FROM job_plot_views WHERE job_id = $1", {text(id)}, true);
  if (PQntuples(res.get()) == 0) return std::nullopt;
  return field(res.get(), 0, 0);
}

bool PostgresJobStore::save_plot_view(const std::string& id, const std::string& view) {
  const std::string op = "save plot view of job '" + id + "'";
  const auto lock = acquire();
  conn_->ensure_connected(op);
  try {
    const ResultPtr res = conn_->exec(
        op,
        "INSERT INTO job_plot_views (job_id, bytes)"
        " SELECT $1, $2::bytea WHERE EXISTS"
        " (SELECT 1 FROM job_results WHERE job_id = $1 AND status = 'succeeded')"
        " ON CONFLICT (job_id) DO NOTHING",
        {text(id), bytes(view)});
    return std::string(PQcmdTuples(res.get())) == "1";
  } catch (const PostgresError& e) {
    if (e.sqlstate() == kSqlStateForeignKeyViolation) return false;  // deleted meanwhile
    throw;
  }
}

std::optional<JobRecord> PostgresJobStore::get(const std::string& id) {
  const std::string op = "get job '" + id + "'";
  const auto lock = acquire();
  conn_->ensure_connected(op);
  const ResultPtr res = conn_->exec(
      op, (std::string("SELECT ") + kRecordColumns + " FROM jobs WHERE id = $1").c_str(),
      {text(id)});
  if (PQntuples(res.get()) == 0) return std::nullopt;
  return row_to_record(res.get(), 0);
}

bool PostgresJobStore::exists(const std::string& id) {
  const std::string op = "look up job '" + id + "'";
  const auto lock = acquire();
  conn_->ensure_connected(op);
  const ResultPtr res = conn_->exec(op, "SELECT 1 FROM jobs WHERE id = $1", {text(id)});
  return PQntuples(res.get()) == 1;
}

std::optional<std::pair<JobRecord, std::optional<std::string>>>
PostgresJobStore::get_with_result(const std::string& id) {
  const std::string op = "get job '" + id + "' with its result";
  const auto lock = acquire();
  conn_->ensure_connected(op);
  const ResultPtr res = conn_->exec(
      op,
      (std::string("SELECT ") + kRecordColumns +
       ", r.document FROM jobs LEFT JOIN job_results r ON r.job_id = jobs.id WHERE jobs.id = $1")
          .c_str(),
      {text(id)});
  if (PQntuples(res.get()) == 0) return std::nullopt;
  constexpr int kDocument = 16;  // after the record's columns
  std::optional<std::string> document;
  if (!PQgetisnull(res.get(), 0, kDocument)) document = field(res.get(), 0, kDocument);
  return std::make_pair(row_to_record(res.get(), 0), std::move(document));
}

std::vector<JobRecord> PostgresJobStore::list() {
  const auto lock = acquire();
  conn_->ensure_connected("list jobs");
  const ResultPtr res = conn_->exec(
      "list jobs",
      (std::string("SELECT ") + kRecordColumns + " FROM jobs ORDER BY created_at, id").c_str(), {});
  std::vector<JobRecord> records;
  records.reserve(static_cast<std::size_t>(PQntuples(res.get())));
  for (int row = 0; row < PQntuples(res.get()); ++row)
    records.push_back(row_to_record(res.get(), row));
  return records;
}

std::optional<std::vector<JobRecord>> PostgresJobStore::list_page(const std::string& status,
                                                                  const std::string& after,
                                                                  std::size_t limit, bool* more) {
  const std::string op = "list jobs";
  // One row more than the page: it says whether others follow.
  std::vector<Param> params{text(std::to_string(limit + 1))};
  if (!status.empty()) params.push_back(text(status));
  const auto status_filter = [&](const char* table) {
    return status.empty() ? std::string() : std::string(" AND ") + table + ".status = $2";
  };
  std::string sql = std::string("SELECT ") + kRecordColumns;
  if (after.empty()) {
    sql += " FROM jobs WHERE true" + status_filter("jobs") +
           " ORDER BY jobs.created_at DESC, jobs.id DESC LIMIT $1::bigint";
  } else {
    // The cursor's (created_at, id) as a row of its own, so that the row comparison is an
    // index condition; the LEFT JOIN keeps one row of NULLs when the cursor exists but nothing
    // follows it, and there is no row at all when no job has that id.
    params.push_back(text(after));
    sql += " FROM (SELECT created_at, id FROM jobs WHERE id = $" + std::to_string(params.size()) +
           ") AS place LEFT JOIN LATERAL (SELECT * FROM jobs AS j"
           " WHERE (j.created_at, j.id) < (place.created_at, place.id)" + status_filter("j") +
           " ORDER BY j.created_at DESC, j.id DESC LIMIT $1::bigint) AS jobs ON true"
           " ORDER BY jobs.created_at DESC, jobs.id DESC";
  }
  const auto lock = acquire();
  conn_->ensure_connected(op);
  const ResultPtr res = conn_->exec(op, sql.c_str(), params);
  const int rows = PQntuples(res.get());
  if (!after.empty() && rows == 0) return std::nullopt;
  std::vector<JobRecord> page;
  page.reserve(std::min<std::size_t>(limit, static_cast<std::size_t>(rows)));
  std::size_t found = 0;
  for (int row = 0; row < rows; ++row) {
    if (PQgetisnull(res.get(), row, 0)) continue;  // the cursor's row of NULLs
    if (++found <= limit) page.push_back(row_to_record(res.get(), row));
  }
  if (more) *more = found > limit;
  return page;
}

std::optional<std::string> PostgresJobStore::load_upload(const std::string& id) {
  const std::string op = "load upload of job '" + id + "'";
  const auto lock = acquire();
  conn_->ensure_connected(op);
  const ResultPtr res =
      conn_->exec(op, "SELECT bytes FROM job_uploads WHERE job_id = $1", {text(id)}, true);
  if (PQntuples(res.get()) == 0) return std::nullopt;
  return field(res.get(), 0, 0);
}

std::optional<std::string> PostgresJobStore::load_result(const std::string& id) {
  const std::string op = "load result of job '" + id + "'";
  const auto lock = acquire();
  conn_->ensure_connected(op);
  const ResultPtr res =
      conn_->exec(op, "SELECT document FROM job_results WHERE job_id = $1", {text(id)});
  if (PQntuples(res.get()) == 0 || PQgetisnull(res.get(), 0, 0)) return std::nullopt;
  return field(res.get(), 0, 0);
}

bool PostgresJobStore::remove(const std::string& id) {
  const std::string op = "remove job '" + id + "'";
  const auto lock = acquire();
  conn_->ensure_connected(op);
  // Uploads, results and the idempotency key go with the job (ON DELETE CASCADE).
  const ResultPtr res = conn_->exec(op, "DELETE FROM jobs WHERE id = $1", {text(id)});
  return std::string(PQcmdTuples(res.get())) == "1";
}

std::string PostgresJobStore::lease_owner(const std::string& id) {
  const std::string op = "lease owner of job '" + id + "'";
  const auto lock = acquire();
  conn_->ensure_connected(op);
  const ResultPtr res =
      conn_->exec(op, "SELECT coalesce(lease_owner, '') FROM jobs WHERE id = $1", {text(id)});
  return PQntuples(res.get()) == 0 ? std::string() : field(res.get(), 0, 0);
}

}  // namespace brdfmap::service
