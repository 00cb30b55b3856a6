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
//  * Every state change of a job is written under that job's own mutex and takes effect in
//    memory only once job.json (or the deletion) is on disk: the API reports what a restart
//    will find. A change that cannot be stored is refused (DELETE: ApiError 507) or, for a
//    fit's final status, leaves the job as stored ("running", run again at the next start)
//    and is reported to the StoreErrorLog.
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
#include <vector>

#include "daemon/jobs/worker_job_queue.h"
#include "daemon/store/job_store.h"

namespace brdfmap::service {

/// The embedded JobQueue: one process, one data directory.
class JobManager : public WorkerJobQueue {
 public:
  JobManager(JobStore& store, int workers, int queue_size, FitRunner runner,
             FinishObserver on_finished = {}, StoreErrorLog on_store_error = {});
  ~JobManager() override;
  JobManager(const JobManager&) = delete;
  JobManager& operator=(const JobManager&) = delete;

  /// Loads the store (re-queueing unfinished jobs) and starts the workers. Returns the
  /// problems met while loading (unreadable job files), for the log.
  std::vector<std::string> start() override;

  /// Stores and queues a new job (`record.id`, created_at and status are set here).
  /// With an idempotency key already used for the same request_hash the first job is returned
  /// (replayed = true); for another hash, ApiError 422. Queue full or stopping: ApiError 503.
  /// `parsed`, the table already parsed from `upload`, is handed to the worker in memory and
  /// dropped once the job ran, as long as the tables so kept for queued jobs hold at most
  /// kQueuedTablesBudget bytes of samples; beyond that the worker parses the stored upload.
  Submitted submit(JobRecord record, const std::string& upload,
                   std::shared_ptr<const BrdfTable> parsed = nullptr) override;
  static constexpr std::size_t kQueuedTablesBudget = 32u << 20;

  std::optional<JobSnapshot> get(const std::string& id) const override;
  /// Walks the newest-first index from the cursor: no other job is copied.
  std::optional<JobPage> list_page(const std::string& status, const std::string& after,
                                   std::size_t limit) const override;

  /// How many jobs the store holds, whatever their status.
  std::size_t job_count() const override;

  /// Cancels a queued or running job, removes a finished one. Concurrent calls for one job are
  /// serialised: one removes it, the later ones find nothing. Throws ApiError 507 (the job
  /// left as it was) when the cancellation or the removal cannot be stored.
  DeleteOutcome cancel_or_remove(const std::string& id, JobSnapshot* cancelled_job) override;

  /// Waits until the job is finished or `timeout` passed; returns its state (nullopt: unknown).
  std::optional<JobSnapshot> wait_finished(const std::string& id,
                                           std::chrono::milliseconds timeout) const override;

  /// fit.json of a job that has one (nullopt also when there is no such job).
  std::optional<std::string> result_json(const std::string& id) const override;
  /// The upload of a job as received; ApiError 404 when there is no such job.
  std::string upload(const std::string& id) const override;
  /// DATA_DIR/jobs/ID/plot_view, written with the result (before result.json) and by
  /// save_plot_view; read and written under the job's mutex, as result.json.
  std::optional<std::string> plot_view(const std::string& id) const override;
  bool save_plot_view(const std::string& id, const std::string& bytes) override;

  std::size_t queue_depth() const override;
  std::size_t running_count() const override;
  /// Ready while the data directory takes new files.
  std::optional<std::string> not_ready_reason() override;

 private:
  struct Job {
    JobRecord record;
    std::optional<JobProgress> progress;
    bool cancel_requested = false;
    /// The upload as the handler parsed it (submit()); null after a restart or once run.
    std::shared_ptr<const BrdfTable> parsed;
    /// Its final status could not be stored: record is what job.json says ("running"), but no
    /// worker runs it; it runs again at the next start. DELETE cancels it like a queued job.
    bool stalled = false;
    /// Serialises this job's state changes with its files (taken before mutex_, never while
    /// holding it).
    std::shared_ptr<std::mutex> io = std::make_shared<std::mutex>();
  };

  /// stop(): the workers wait on `work_`.
  void wake_workers() override;
  void worker_loop();
  void run_one(const std::string& id);
  /// save_record; false (and the StoreErrorLog told) when it could not be stored.
  bool persist(const JobRecord& record, const char* what);
  /// The job's io mutex, or nullptr when there is no such job.
  std::shared_ptr<std::mutex> io_mutex(const std::string& id) const;

  JobStore& store_;
  int worker_count_;
  std::size_t queue_size_;
  std::condition_variable work_;             ///< the queue got a job or stopping_ was set
  std::map<std::string, Job> jobs_;
  /// (created_at, id) of every job in jobs_, newest first: the list order (job_queue.h).
  std::set<std::pair<std::string, std::string>, std::greater<>> newest_first_;
  std::deque<std::string> queue_;
  std::map<std::string, std::string> idempotency_;  ///< key -> job id
  std::size_t running_ = 0;
  std::mutex submit_mutex_;  ///< serialises submissions (idempotency check + store write)
};

}  // namespace brdfmap::service
