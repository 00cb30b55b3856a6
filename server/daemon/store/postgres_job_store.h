// PostgresJobStore: fit jobs, their uploads, results and idempotency keys in a PostgreSQL
// database shared by any number of brdfmapd replicas (the JobStore keeps them in one data
// directory instead).
//
//  * The constructor connects and applies the schema migrations this build knows (table
//    schema_migrations; one transaction per migration under pg_advisory_xact_lock, so replicas
//    starting at once apply each migration exactly once). A database whose schema is newer than
//    this build is refused rather than written with an older idea of the tables.
//  * Work is shared by leases: claim() takes the oldest queued job, or a running one whose lease
//    has expired, with SELECT ... FOR UPDATE SKIP LOCKED, so two replicas never take the same
//    job while its lease holds. Lease times are the database's clock, not the replicas'.
//  * complete() writes the result once: the results table's primary key is the job id and the
//    job's UPDATE requires the caller to hold the lease, both in one transaction. A second
//    writer is refused by the database (unique violation or no row owned), not by timing.
//  * Every statement is parameterised and prepared once per connection (PQsendPrepare, then
//    PQsendQueryPrepared); uploads travel as binary bytea. Migrations and transaction control
//    run unprepared.
//  * One connection per object, used under a mutex. A broken connection (database restarted)
//    fails the operation in progress with PostgresError and is re-established at the next one;
//    nothing is retried behind the caller's back, since a statement may have committed.
//  * Nothing waits on the database without bound: connecting, each statement (no progress for
//    `timeout`) and the wait for the mutex each give up after `timeout` with PostgresError, so a
//    frozen database fails a request within about twice `timeout` instead of holding its thread.
#pragma once

#include <chrono>
#include <cstddef>
#include <memory>
#include <mutex>
#include <optional>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "daemon/store/job_store.h"

namespace brdfmap::service {

/// A failed database operation: what the store was doing, the server's message and, when the
/// server sent one, the SQLSTATE code.
class PostgresError : public std::runtime_error {
 public:
  PostgresError(const std::string& operation, const std::string& message, std::string sqlstate);
  const std::string& sqlstate() const { return sqlstate_; }

 private:
  std::string sqlstate_;
};

/// What create() did with a record.
struct CreateOutcome {
  enum class Kind {
    created,   ///< the job was stored
    replayed,  ///< the idempotency key was known with the same request hash: `record` is that job
    key_conflict,  ///< the key was known with another request hash: `record` is the other job
  };
  Kind kind = Kind::created;
  JobRecord record;
};

/// What complete() did.
enum class CompleteOutcome {
  completed,          ///< status and result written
  already_completed,  ///< refused: the job already has a result
  not_lease_owner,    ///< refused: the job is not running under this replica's lease (or is gone)
};
const char* to_string(CompleteOutcome outcome);

/// What cancel() did.
enum class CancelOutcome {
  cancelled,  ///< a queued job: now cancelled, with its (empty) result row
  requested,  ///< a running job: flagged; its lease owner stops it at the next renewal
  finished,   ///< nothing to cancel: the job had finished
  not_found,
};

class PostgresJobStore {
 public:
  /// `conninfo` is a libpq connection string or URI (the daemon's BRDFMAP_DATABASE_URL).
  /// Connects and migrates; throws PostgresError naming the step that failed.
  /// `timeout` bounds every wait on the database (see above).
  explicit PostgresJobStore(const std::string& conninfo,
                            std::chrono::milliseconds timeout = std::chrono::milliseconds(5000));
  ~PostgresJobStore();
  PostgresJobStore(const PostgresJobStore&) = delete;
  PostgresJobStore& operator=(const PostgresJobStore&) = delete;

  /// The newest schema version this build knows (the number of its migrations).
  static int latest_schema_version();
  /// The newest version recorded in schema_migrations.
  int schema_version();

  /// Stores a new queued job with its upload. With an idempotency key, the key is unique
  /// across the database: a replay returns the existing job (replayed or key_conflict by the
  /// request hash) and stores nothing.
  CreateOutcome create(const JobRecord& record, const std::string& upload);

  /// Takes the oldest claimable job (queued, or running with an expired lease): status
  /// running, lease owner `replica_id` until now + `lease_seconds`, attempts + 1.
  /// std::nullopt when there is none.
  std::optional<JobRecord> claim(const std::string& replica_id, double lease_seconds);

  /// Extends the lease to now + `lease_seconds` when `replica_id` still holds an unexpired
  /// lease on a running job; false otherwise (the replica must stop working on it). renew()
  /// without the cancellation flag.
  bool heartbeat(const std::string& id, const std::string& replica_id, double lease_seconds);

  /// Finishes a running job owned by `replica_id` with a final `status` (succeeded, failed or
  /// cancelled), its fit.json (std::nullopt when there is none) and `error`. The lease may
  /// have expired as long as no other replica has claimed the job since. A job whose
  /// cancellation was requested (cancel()) is written as cancelled, without the document;
  /// `written_status` (when given) receives the status written.
  /// A succeeded job's `plot_view` (FitOutcome::plot_view; none when empty) is written in the
  /// same transaction.
  CompleteOutcome complete(const std::string& id, const std::string& replica_id, JobStatus status,
                           const std::optional<std::string>& result_json,
                           const std::string& error = "", JobStatus* written_status = nullptr,
                           const std::string& plot_view = "");

  /// heartbeat() that also reports whether a cancellation was requested (cancel()):
  /// std::nullopt when the lease is lost, else the flag.
  std::optional<bool> renew(const std::string& id, const std::string& replica_id,
                            double lease_seconds);

  /// Gives a running job owned by `replica_id` back to the queue (a stopping replica); false
  /// when it does not hold it.
  bool release(const std::string& id, const std::string& replica_id);

  /// DELETE of an unfinished job: a queued one is cancelled at once (status and result row,
  /// `error` as the reason, written as `replica_id`), a running one is flagged for its owner.
  CancelOutcome cancel(const std::string& id, const std::string& replica_id,
                       const std::string& error);

  /// One round trip (readiness); throws PostgresError when the database does not answer.
  void ping();

  /// How many jobs are queued, running and stored in all.
  struct Counts {
    std::size_t queued = 0, running = 0, total = 0;
  };
  Counts counts();
  /// How many jobs are queued, counting no further than `cap` (the queue bound an upload is
  /// checked against): reads at most `cap` entries of the index of queued and running jobs,
  /// where counts() reads every job.
  std::size_t queued_up_to(std::size_t cap);

  std::optional<JobRecord> get(const std::string& id);
  /// Whether a job with this id is stored (one key lookup that reads nothing else).
  bool exists(const std::string& id);
  /// get() and load_result() in one statement: the record and its result document
  /// (std::nullopt when it has none yet); std::nullopt when the job does not exist.
  std::optional<std::pair<JobRecord, std::optional<std::string>>> get_with_result(
      const std::string& id);
  /// Every job, oldest first.
  std::vector<JobRecord> list();
  /// One page of jobs, newest first (created_at, then id, both descending): those after the
  /// job `after` (from the newest when empty) with `status` (any when empty), at most `limit`;
  /// `more` says whether others follow. nullopt when `after` names no job. One statement: the
  /// cursor's place is looked up and the index jobs_newest_first walked from it (keyset
  /// pagination), reading `limit` + 1 rows, never every job.
  std::optional<std::vector<JobRecord>> list_page(const std::string& status,
                                                  const std::string& after, std::size_t limit,
                                                  bool* more);
  /// The upload bytes; std::nullopt when the job does not exist.
  std::optional<std::string> load_upload(const std::string& id);
  /// The result document; std::nullopt when the job has none (yet).
  std::optional<std::string> load_result(const std::string& id);
  /// The plot view stored with a succeeded job's result; std::nullopt when it has none.
  std::optional<std::string> load_plot_view(const std::string& id);
  /// Stores a plot view made after the fit for a succeeded job that has none; false when the
  /// job is not (or no longer) a succeeded one, or already has one.
  bool save_plot_view(const std::string& id, const std::string& view);
  /// Deletes the job with its upload, result and idempotency key; false when it did not exist.
  bool remove(const std::string& id);

  /// The replica holding the job's lease; empty when none (readiness and tests).
  std::string lease_owner(const std::string& id);

 private:
  struct Connection;
  void migrate();
  /// The mutex within `timeout_`, or PostgresError.
  std::unique_lock<std::timed_mutex> acquire();
  std::chrono::milliseconds timeout_;
  std::timed_mutex mutex_;
  std::unique_ptr<Connection> conn_;
};

}  // namespace brdfmap::service
