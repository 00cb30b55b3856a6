// ReplicaJobManager: the JobQueue of brdfmapd --store postgres. Jobs, uploads and results live
// in one PostgreSQL database (PostgresJobStore) that any number of replicas share:
//
//  * submit() answers only once the job's row and upload are committed (the acknowledgement
//    point), then wakes this replica's idle workers.
//  * Each worker claims the oldest queued job (or one whose lease expired: its replica died)
//    on its own connection, polling every `poll_interval` while idle. A heartbeat thread renews
//    the leases of the fits running here every lease/3; a lease found lost stops the fit
//    without writing anything (another replica has it), a cancellation requested through any
//    replica stops it as cancelled. The result is written once by complete(), retried while
//    the database is unreachable.
//  * Every read (GET of a job, a result, a list) goes to the database, so any replica answers
//    for every job (a finished job read before asks only whether it still exists:
//    finished_jobs.h). While the database cannot be reached, reads and submissions throw ApiError
//    503 (problem type database-unavailable, Retry-After) and the workers wait; connections are
//    re-established by the store at the next operation, so the replica recovers by itself.
//  * stop() interrupts the fits running here and gives their jobs back to the queue.
#pragma once

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "daemon/jobs/finished_jobs.h"
#include "daemon/jobs/worker_job_queue.h"
#include "daemon/store/postgres_job_store.h"

namespace brdfmap::service {

class ReplicaJobManager : public WorkerJobQueue {
 public:
  struct Options {
    std::string conninfo;      ///< libpq connection string or URI
    std::string replica_id;    ///< the lease owner name of this replica
    int workers = 1;           ///< fit workers; 0 = accept and serve jobs but run none
    int queue_size = 64;       ///< queued jobs (in the whole database) before submit() answers 503
    double lease_seconds = 30;
    std::chrono::milliseconds poll_interval{500};
    /// How long an HTTP request waits on the database (a connection, a statement without
    /// progress) before it is answered 503; the workers and lease renewals wait 5 s.
    std::chrono::milliseconds request_db_timeout{1000};
    /// Connections shared by the HTTP requests (a pool: a request takes a free one). Why 8:
    /// with 4, the 64-client mix on two replicas queued status reads behind uploads.
    int read_connections = 8;
    /// Requests that may wait for a connection at once; one more is answered 503 at once
    /// (0: no bound). The daemon sets it to its HTTP threads less the connections and a few:
    /// with the database frozen, every waiting request holds an HTTP thread for
    /// request_db_timeout, and /livez must still find a thread at once.
    int max_waiting_requests = 0;
  };
  /// Tells about what the replica did that the log should show (claims lost, outages).
  using InfoLog = std::function<void(const std::string& message)>;

  /// Connects (and migrates the schema): throws PostgresError naming what failed, so that a
  /// missing or unreachable database stops the daemon at startup.
  ReplicaJobManager(Options options, FitRunner runner, FinishObserver on_finished = {},
                    StoreErrorLog on_store_error = {}, InfoLog on_info = {});
  ~ReplicaJobManager() override;
  ReplicaJobManager(const ReplicaJobManager&) = delete;
  ReplicaJobManager& operator=(const ReplicaJobManager&) = delete;

  std::vector<std::string> start() override;
  Submitted submit(JobRecord record, const std::string& upload,
                   std::shared_ptr<const BrdfTable> parsed = nullptr) override;
  /// A finished job read before (FinishedJobs) costs a key lookup on the database; any other
  /// one statement (PostgresJobStore::get_with_result for get_with_result).
  std::optional<JobSnapshot> get(const std::string& id) const override;
  std::optional<JobWithResult> get_with_result(const std::string& id) const override;
  /// One statement on the database (PostgresJobStore::list_page).
  std::optional<JobPage> list_page(const std::string& status, const std::string& after,
                                   std::size_t limit) const override;
  /// The last count of stored jobs (refreshed by the heartbeat thread; metrics only).
  std::size_t job_count() const override;
  DeleteOutcome cancel_or_remove(const std::string& id, JobSnapshot* cancelled_job) override;
  /// Polls the database; on an outage returns the last state it read (the job was
  /// acknowledged already, a 503 now would make the client send it again).
  std::optional<JobSnapshot> wait_finished(const std::string& id,
                                           std::chrono::milliseconds timeout) const override;
  std::optional<std::string> result_json(const std::string& id) const override;
  std::string upload(const std::string& id) const override;
  /// The job_plot_views row, written with the result (PostgresJobStore::complete) or by
  /// save_plot_view: any replica draws a large table's plots from it. 503 ApiError while the
  /// database cannot be reached.
  std::optional<std::string> plot_view(const std::string& id) const override;
  bool save_plot_view(const std::string& id, const std::string& bytes) override;
  /// The last count of queued jobs in the database (refreshed by the heartbeat thread).
  std::size_t queue_depth() const override;
  /// Fits running on this replica.
  std::size_t running_count() const override;
  /// Not ready while the database does not answer.
  std::optional<std::string> not_ready_reason() override;

  const std::string& replica_id() const { return options_.replica_id; }

 private:
  /// A fit running on this replica.
  struct Running {
    std::optional<JobProgress> progress;
    bool cancel_requested = false;  ///< DELETE through any replica
    bool lease_lost = false;        ///< another replica may have it now: write nothing
  };

  void worker_loop(PostgresJobStore& store);
  void run_claimed(PostgresJobStore& store, const JobRecord& record);
  void heartbeat_loop();
  /// Writes the final state, retrying while the database is unreachable; false when it could
  /// not be written (lease lost, or stopping during an outage: the lease then expires).
  /// `*status` becomes the status written (cancelled when a DELETE came first).
  bool finish(PostgresJobStore& store, const std::string& id, JobStatus* status,
              const std::optional<std::string>& result_json, const std::string& error,
              const std::string& plot_view = "");
  /// Sleeps up to `d` or until stop(); true when stopping.
  bool pause(std::chrono::milliseconds d) const;
  JobSnapshot snapshot(const JobRecord& record) const;
  /// Reports a database failure once per outage (and its end once).
  void note_outage(const std::string& what) const;
  void note_recovered() const;

  Options options_;
  InfoLog on_info_;

  /// A free connection of the HTTP requests' pool, given back when the lease ends (at the end
  /// of the full expression for `reads()->get(id)`). The time from asking for it to giving it
  /// back is the request's database time (http/server_timing.h).
  class ReadLease {
   public:
    ReadLease(const ReplicaJobManager& owner, PostgresJobStore& store,
              std::chrono::steady_clock::time_point asked)
        : owner_(&owner), store_(&store), asked_(asked) {}
    ReadLease(const ReadLease&) = delete;
    ReadLease& operator=(const ReadLease&) = delete;
    ~ReadLease();
    PostgresJobStore* operator->() const { return store_; }

   private:
    const ReplicaJobManager* owner_;
    PostgresJobStore* store_;
    std::chrono::steady_clock::time_point asked_;  ///< when the request asked for it
  };
  /// Status reads, lists and readiness (`quick`) may take any free connection; the other
  /// requests leave kQuickReserve of them free for those.
  enum class ReadKind { quick, bulk };
  static constexpr std::size_t kQuickReserve = 2;
  /// Waits up to request_db_timeout for a free connection; PostgresError (503) when none frees.
  ReadLease reads(ReadKind kind = ReadKind::bulk) const;
  std::vector<std::unique_ptr<PostgresJobStore>> reads_;  ///< HTTP requests
  mutable std::mutex reads_mutex_;
  mutable std::condition_variable read_freed_;
  mutable std::vector<PostgresJobStore*> free_reads_;  ///< the ones no request holds
  mutable int waiting_reads_ = 0;  ///< requests waiting for a free connection (under reads_mutex_)
  std::unique_ptr<PostgresJobStore> heartbeats_;  ///< lease renewals and gauges
  std::vector<std::unique_ptr<PostgresJobStore>> worker_stores_;

  /// Finished jobs read by requests (status reads of the same jobs are the most frequent
  /// request): kept with their results, asked for by id, answered once the database says
  /// the job still exists. Why 256 and 16 MiB: a few result documents of a few KB each per
  /// job being watched; a job not kept costs one full read.
  mutable FinishedJobs finished_{256, std::size_t{16} << 20};
  std::map<std::string, Running> running_;
  std::uint64_t wake_generation_ = 0;
  mutable std::atomic<bool> outage_{false};
  std::atomic<std::size_t> queued_gauge_{0};
  std::atomic<std::size_t> total_gauge_{0};
};

}  // namespace brdfmap::service
