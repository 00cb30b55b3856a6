// JobQueue: what the HTTP routes ask of the fit jobs, whichever store keeps them. Two
// implementations give the same API and answers:
//
//  * JobManager (job_manager.h): the embedded store, one brdfmapd on one data directory; the
//    default.
//  * ReplicaJobManager (replica_job_manager.h): the PostgreSQL store shared by any number of
//    brdfmapd replicas (--store postgres); every read goes to the database, work is claimed
//    under leases.
//
// Errors leave as ApiError (problem.h): 404/409/422 for the request, 503 with Retry-After when
// the store cannot answer now (queue full, stopping, database unreachable), 507 for a full disk.
#pragma once

#include <chrono>
#include <cstddef>
#include <functional>
#include <limits>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "daemon/store/job_store.h"

namespace brdfmap {
struct BrdfTable;
}  // namespace brdfmap

namespace brdfmap::service {

/// Progress of a running job, as last reported by the fit.
struct JobProgress {
  std::string stage;
  int outer_iteration = 0;
  int inner_iteration = 0;
  double objective = std::numeric_limits<double>::quiet_NaN();  ///< NaN: the stage has none
  double fraction = 0.0;
};

/// A consistent copy of one job's state.
struct JobSnapshot {
  JobRecord record;
  std::optional<JobProgress> progress;  ///< set while running and reported
};

/// What a fit run produced: the fit.json document and whether the fit itself failed.
struct FitOutcome {
  std::string result_json;
  bool fit_failed = false;
  std::string reason;  ///< the fit's failure reason
  /// What the plots draw of a large measured table (fit_backend.h stored_plot_view), stored
  /// with the result when the store keeps such files; empty: none.
  std::string plot_view;
};

/// Reports progress; returns false when the job must stop (cancelled or shutting down).
using JobProgressSink = std::function<bool(const JobProgress&)>;

/// What a worker fits. A job submitted by this process carries the table its handler parsed
/// (to validate the upload), so the upload is not parsed a second time; a job loaded from the
/// store after a restart carries only the stored bytes.
struct JobUpload {
  std::string bytes;                         ///< empty when `parsed` is set (not read then)
  std::shared_ptr<const BrdfTable> parsed;   ///< null: parse `bytes`
};

/// Runs one fit. Throws brdfmap::Cancelled when the sink returned false, anything else for a
/// failure (the message becomes the job's error).
using FitRunner = std::function<FitOutcome(const JobRecord& record, const JobUpload& upload,
                                           const JobProgressSink& progress)>;

/// Called once per finished run with the outcome ("succeeded", "failed", "cancelled") and
/// the run's duration in seconds.
using FinishObserver = std::function<void(const std::string& outcome, double seconds)>;

/// Told about every state change that could not be stored (the message names the job).
using StoreErrorLog = std::function<void(const std::string& message)>;

/// One job with its fit.json, when it has one.
struct JobWithResult {
  JobSnapshot job;
  std::optional<std::string> result_json;
};

/// One page of JobQueue::list_page().
struct JobPage {
  std::vector<JobSnapshot> jobs;
  bool more = false;  ///< other jobs with the requested status follow this page
};

// The order of JobQueue::list_page(): newest first by created_at, then by id, both descending
// (created_at to the millisecond, as JobRecord shows it; ids as 16 hex digits).

class JobQueue {
 public:
  virtual ~JobQueue() = default;

  /// Result of submit(): the job and whether it is an idempotent replay of an earlier one.
  struct Submitted {
    JobSnapshot job;
    bool replayed = false;
  };
  enum class DeleteOutcome { not_found, cancelled, removed };

  /// Opens the store and starts the workers; returns problems for the log.
  virtual std::vector<std::string> start() = 0;
  /// Stores and queues a new job; returns once it is durable (the acknowledgement point).
  /// A reused idempotency key returns the first job (same request_hash) or ApiError 422.
  virtual Submitted submit(JobRecord record, const std::string& upload,
                           std::shared_ptr<const BrdfTable> parsed = nullptr) = 0;
  virtual std::optional<JobSnapshot> get(const std::string& id) const = 0;
  /// get() with result_json() of a finished job (not of a cancelled one): what GET
  /// /v1/fits/{id} answers. Here two calls; a store that answers both at once (the database,
  /// in one statement) overrides it.
  virtual std::optional<JobWithResult> get_with_result(const std::string& id) const {
    std::optional<JobSnapshot> job = get(id);
    if (!job) return std::nullopt;
    JobWithResult found{std::move(*job), std::nullopt};
    if (is_finished(found.job.record.status) && found.job.record.status != JobStatus::cancelled) {
      found.result_json = result_json(id);
    }
    return found;
  }
  /// One page of the list, newest first (the order above): the jobs that come after the
  /// job `after` (from the newest when empty) with `status` (any when empty), at most `limit`.
  /// nullopt when `after` names no job. The job `after` marks its place whatever its status.
  /// Each store computes the page itself (an index walked from the cursor, never every job
  /// read and paged), so a page costs about `limit` jobs however many are stored (more only
  /// with a status filter that few jobs match).
  virtual std::optional<JobPage> list_page(const std::string& status, const std::string& after,
                                           std::size_t limit) const = 0;
  virtual std::size_t job_count() const = 0;
  /// Cancels a queued or running job, removes a finished one.
  virtual DeleteOutcome cancel_or_remove(const std::string& id, JobSnapshot* cancelled_job) = 0;
  /// Waits until the job is finished or `timeout` passed; nullopt when there is no such job.
  virtual std::optional<JobSnapshot> wait_finished(const std::string& id,
                                                   std::chrono::milliseconds timeout) const = 0;
  /// fit.json of a job that has one (nullopt also when there is no such job).
  virtual std::optional<std::string> result_json(const std::string& id) const = 0;
  /// The upload as received; ApiError 404 when there is no such job.
  virtual std::string upload(const std::string& id) const = 0;
  /// The stored plot view of a succeeded job (FitOutcome::plot_view), nullopt when there is
  /// none or the store keeps none (here: none).
  virtual std::optional<std::string> plot_view(const std::string& /*id*/) const { return std::nullopt; }
  /// Stores a plot view made after the fit (its plots parsed the upload) for a succeeded job;
  /// false when it was not stored (no such job, not succeeded, a store that keeps none).
  /// Throws when the store cannot write it.
  virtual bool save_plot_view(const std::string& /*id*/, const std::string& /*bytes*/) { return false; }
  /// Wakes every wait_finished() caller and makes later calls return at once (shutdown).
  virtual void release_waiters() = 0;
  /// Stops the workers; running fits are left to run again (idempotent).
  virtual void stop() = 0;
  virtual std::size_t queue_depth() const = 0;
  virtual std::size_t running_count() const = 0;
  /// Why the store cannot take work now (readiness); nullopt when it can.
  virtual std::optional<std::string> not_ready_reason() = 0;
};

}  // namespace brdfmap::service
