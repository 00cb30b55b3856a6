// JobManager: the bounded fit queue, the worker pool and the live state of every job, on top
// of the crash-safe JobStore.
//
//  * submit() stores the upload and job.json before it returns (the acknowledgement point),
//    then queues the job; when `queue_size` jobs already wait it throws ApiError 503 with
//    Retry-After instead of queueing (never a hang).
//  * `workers` threads take jobs in submission order. A worker count of 0 stores jobs without
//    running them (maintenance mode; the tests use it to fill the queue deterministically).
//  * start() loads the store: finished jobs are served as they are, queued and running ones
//    (a crash or a stop interrupted them) are queued again in creation order.
//  * stop() lets no new job start, interrupts running fits through their progress callback
//    and leaves them queued on disk for the next start.
#pragma once

#include <chrono>
#include <condition_variable>
#include <cstddef>
#include <deque>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <set>
#include <string>
#include <thread>
#include <vector>

#include "daemon/job_store.h"

namespace brdfmap::service {

/// Progress of a running job, as last reported by the fit.
struct JobProgress {
  std::string stage;
  int outer_iteration = 0;
  int inner_iteration = 0;
  double objective = 0.0;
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
};

/// Reports progress; returns false when the job must stop (cancelled or shutting down).
using JobProgressSink = std::function<bool(const JobProgress&)>;

/// Runs one fit from the stored upload. Throws brdfmap::Cancelled when the sink returned
/// false, anything else for a failure (the message becomes the job's error).
using FitRunner = std::function<FitOutcome(const JobRecord& record, const std::string& upload,
                                           const JobProgressSink& progress)>;

/// Called once per finished run with the outcome ("succeeded", "failed", "cancelled") and
/// the run's duration in seconds.
using FinishObserver = std::function<void(const std::string& outcome, double seconds)>;

class JobManager {
 public:
  JobManager(JobStore& store, int workers, int queue_size, FitRunner runner,
             FinishObserver on_finished = {});
  ~JobManager();
  JobManager(const JobManager&) = delete;
  JobManager& operator=(const JobManager&) = delete;

  /// Loads the store (re-queueing unfinished jobs) and starts the workers. Returns the
  /// problems met while loading (unreadable job files), for the log.
  std::vector<std::string> start();

  /// Result of submit(): the job and whether it is an idempotent replay of an earlier one.
  struct Submitted {
    JobSnapshot job;
    bool replayed = false;
  };

  /// Stores and queues a new job (`record.id`, created_at and status are set here).
  /// With an idempotency key already used for the same request_hash the first job is returned
  /// (replayed = true); for another hash, ApiError 422. Queue full or stopping: ApiError 503.
  Submitted submit(JobRecord record, const std::string& upload);

  std::optional<JobSnapshot> get(const std::string& id) const;
  /// Every job, newest first.
  std::vector<JobSnapshot> list() const;

  enum class DeleteOutcome { not_found, cancelled, removed };
  /// Cancels a queued or running job, removes a finished one.
  DeleteOutcome cancel_or_remove(const std::string& id, JobSnapshot* cancelled_job);

  /// Waits until the job is finished or `timeout` passed; returns its state (nullopt: unknown).
  std::optional<JobSnapshot> wait_finished(const std::string& id,
                                           std::chrono::milliseconds timeout) const;

  /// fit.json of a job that has one.
  std::optional<std::string> result_json(const std::string& id) const;
  /// The upload of a job as received.
  std::string upload(const std::string& id) const;

  /// Wakes every wait_finished() caller now and makes later calls return at once (shutdown:
  /// a request waiting for a fit must not hold up the graceful stop).
  void release_waiters();

  /// Stops the workers (see the file comment). Idempotent.
  void stop();

  std::size_t queue_depth() const;
  std::size_t running_count() const;

 private:
  struct Job {
    JobRecord record;
    std::optional<JobProgress> progress;
    bool cancel_requested = false;
  };

  void worker_loop();
  void run_one(const std::string& id);
  void persist(const JobRecord& record);  ///< save_record; errors logged into the record only

  JobStore& store_;
  int worker_count_;
  std::size_t queue_size_;
  FitRunner runner_;
  FinishObserver on_finished_;

  mutable std::mutex mutex_;
  mutable std::condition_variable changed_;  ///< any job changed state
  std::condition_variable work_;             ///< the queue got a job or stopping_ was set
  std::map<std::string, Job> jobs_;
  std::deque<std::string> queue_;
  std::map<std::string, std::string> idempotency_;  ///< key -> job id
  std::size_t running_ = 0;
  bool stopping_ = false;
  bool waiters_released_ = false;
  std::mutex submit_mutex_;  ///< serialises submissions (idempotency check + store write)
  std::vector<std::thread> threads_;
};

}  // namespace brdfmap::service
