#include "daemon/jobs/replica_job_manager.h"

#include <algorithm>
#include <limits>

#include "daemon/http/problem.h"
#include "daemon/http/server_timing.h"
#include "math/errors.h"

namespace brdfmap::service {
namespace {

// How often a final state that could not be written is tried again during an outage.
constexpr auto kFinishRetry = std::chrono::milliseconds(500);
// How often wait_finished() reads the job again.
constexpr auto kWaitPoll = std::chrono::milliseconds(100);

ApiError database_unavailable(const PostgresError&) {
  // Why 503 and not 500: the request was fine and will succeed once the database answers;
  // nothing was stored (or, for a read, nothing changed).
  // The detail names no host, port or server message (they stay in the log: note_outage).
  return ApiError(503, "database-unavailable", "the job database cannot be reached; retry shortly",
                  {{"Retry-After", "2"}});
}

}  // namespace

ReplicaJobManager::ReplicaJobManager(Options options, FitRunner runner,
                                     FinishObserver on_finished, StoreErrorLog on_store_error,
                                     InfoLog on_info)
    : WorkerJobQueue(std::move(runner), std::move(on_finished), std::move(on_store_error)),
      options_(std::move(options)),
      on_info_(std::move(on_info)) {
  options_.workers = std::max(0, options_.workers);
  // The first connection migrates the schema; the others find it done.
  for (int i = 0; i < std::max(1, options_.read_connections); ++i) {
    reads_.push_back(std::make_unique<PostgresJobStore>(options_.conninfo, options_.request_db_timeout));
    free_reads_.push_back(reads_.back().get());
  }
  heartbeats_ = std::make_unique<PostgresJobStore>(options_.conninfo);
  for (int i = 0; i < options_.workers; ++i) {
    worker_stores_.push_back(std::make_unique<PostgresJobStore>(options_.conninfo));
  }
}

ReplicaJobManager::~ReplicaJobManager() { stop(); }

// Why a pool rather than the connections in turn: a request given a connection that a slow
// statement holds (an upload's insert, a full list) waited behind it while others stood idle.
ReplicaJobManager::ReadLease ReplicaJobManager::reads(ReadKind kind) const {
  const auto asked = std::chrono::steady_clock::now();
  std::unique_lock<std::mutex> lock(reads_mutex_);
  // Why a reserve: uploads and DELETEs hold a connection for several statements each; when a
  // burst of them took every connection, the status reads and lists behind them waited for
  // whole transactions.
  const std::size_t reserve =
      kind == ReadKind::quick ? 0 : std::min<std::size_t>(kQuickReserve, reads_.size() - 1);
  const auto available = [this, reserve] { return free_reads_.size() > reserve; };
  if (!available() && options_.max_waiting_requests > 0 && waiting_reads_ >= options_.max_waiting_requests) {
    server_timing::add_database(std::chrono::steady_clock::now() - asked);
    throw PostgresError("wait for a database connection",
                        "all " + std::to_string(reads_.size()) + " connections for requests are busy and " +
                            std::to_string(waiting_reads_) + " requests already wait for one",
                        "");
  }
  ++waiting_reads_;
  const bool freed = read_freed_.wait_for(lock, options_.request_db_timeout, available);
  --waiting_reads_;
  if (!freed) {
    server_timing::add_database(std::chrono::steady_clock::now() - asked);
    throw PostgresError("wait for a database connection",
                        "all " + std::to_string(reads_.size()) + " connections for requests stayed busy for " +
                            std::to_string(options_.request_db_timeout.count()) + " ms",
                        "");
  }
  PostgresJobStore* store = free_reads_.back();
  free_reads_.pop_back();
  return ReadLease(*this, *store, asked);
}

ReplicaJobManager::ReadLease::~ReadLease() {
  server_timing::add_database(std::chrono::steady_clock::now() - asked_);
  {
    std::lock_guard<std::mutex> lock(owner_->reads_mutex_);
    owner_->free_reads_.push_back(store_);
  }
  // All: the waiters ask for different numbers of free connections (the reserve).
  owner_->read_freed_.notify_all();
}

std::vector<std::string> ReplicaJobManager::start() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stopping_ = false;
    waiters_released_ = false;
  }
  try {
    const auto counts = reads()->counts();
    queued_gauge_ = counts.queued;
    total_gauge_ = counts.total;
  } catch (const PostgresError& e) {
    note_outage(e.what());
  }
  threads_.emplace_back([this] { heartbeat_loop(); });
  for (auto& store : worker_stores_) {
    PostgresJobStore* s = store.get();
    threads_.emplace_back([this, s] { worker_loop(*s); });
  }
  return {};
}

JobQueue::Submitted ReplicaJobManager::submit(JobRecord record, const std::string& upload,
                                              std::shared_ptr<const BrdfTable> /*parsed*/) {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    if (stopping_) {
      throw ApiError(503, "stopping", "the service is stopping; retry shortly",
                     {{"Retry-After", "5"}});
    }
  }
  record.id = new_job_id();
  record.status = JobStatus::queued;
  // Why empty: the database's clock stamps it, so the claim order is the same for every
  // replica whatever their clocks say.
  record.created_at.clear();
  CreateOutcome outcome;
  try {
    // One connection for the check and the creation: an upload waits for the pool once.
    const ReadLease store = reads();
    const auto queue_size = static_cast<std::size_t>(std::max(0, options_.queue_size));
    if (store->queued_up_to(queue_size) >= queue_size) {
      throw ApiError(503, "queue-full",
                     "the fit queue is full (" + std::to_string(options_.queue_size) +
                         " jobs waiting); retry later",
                     {{"Retry-After", "5"}});
    }
    // The acknowledgement point: create() returns once its transaction committed.
    outcome = store->create(record, upload);
    note_recovered();
  } catch (const PostgresError& e) {
    note_outage(e.what());
    if (on_store_error_) on_store_error_("new job " + record.id + ": cannot store it: " + e.what());
    throw database_unavailable(e);
  }
  switch (outcome.kind) {
    case CreateOutcome::Kind::created:
      break;
    case CreateOutcome::Kind::replayed:
      return {snapshot(outcome.record), true};
    case CreateOutcome::Kind::key_conflict:
      throw ApiError(422, "idempotency-key-reused",
                     "Idempotency-Key '" + record.idempotency_key + "' was used for job " +
                         outcome.record.id + " with a different body or options");
  }
  {
    std::lock_guard<std::mutex> lock(mutex_);
    ++wake_generation_;
  }
  changed_.notify_all();
  return {snapshot(outcome.record), false};
}

JobSnapshot ReplicaJobManager::snapshot(const JobRecord& record) const {
  JobSnapshot snap{record, std::nullopt};
  if (record.status == JobStatus::running) {
    std::lock_guard<std::mutex> lock(mutex_);
    const auto it = running_.find(record.id);
    if (it != running_.end()) snap.progress = it->second.progress;
  }
  return snap;
}

std::optional<JobSnapshot> ReplicaJobManager::get(const std::string& id) const {
  if (const auto kept = finished_.find(id)) {
    try {
      if (reads()->exists(id)) return kept->job;
    } catch (const PostgresError& e) {
      note_outage(e.what());
      throw database_unavailable(e);
    }
    finished_.forget(id);  // deleted, maybe through another replica
    return std::nullopt;
  }
  std::optional<JobRecord> record;
  try {
    record = reads()->get(id);
  } catch (const PostgresError& e) {
    note_outage(e.what());
    throw database_unavailable(e);
  }
  if (!record) return std::nullopt;
  return snapshot(*record);
}

std::optional<JobWithResult> ReplicaJobManager::get_with_result(const std::string& id) const {
  if (const auto kept = finished_.find(id)) {
    try {
      if (reads(ReadKind::quick)->exists(id)) return *kept;
    } catch (const PostgresError& e) {
      note_outage(e.what());
      throw database_unavailable(e);
    }
    finished_.forget(id);  // deleted, maybe through another replica
    return std::nullopt;
  }
  std::optional<std::pair<JobRecord, std::optional<std::string>>> found;
  try {
    found = reads(ReadKind::quick)->get_with_result(id);
  } catch (const PostgresError& e) {
    note_outage(e.what());
    throw database_unavailable(e);
  }
  if (!found) return std::nullopt;
  // As JobQueue::get_with_result: a cancelled job's result row carries no document to show.
  std::optional<std::string> result;
  if (found->first.status != JobStatus::cancelled) result = std::move(found->second);
  JobWithResult job{snapshot(found->first), std::move(result)};
  finished_.remember(job);  // only when finished
  return job;
}

std::optional<JobPage> ReplicaJobManager::list_page(const std::string& status,
                                                    const std::string& after,
                                                    std::size_t limit) const {
  std::optional<std::vector<JobRecord>> records;
  JobPage page;
  try {
    records = reads(ReadKind::quick)->list_page(status, after, limit, &page.more);
  } catch (const PostgresError& e) {
    note_outage(e.what());
    throw database_unavailable(e);
  }
  if (!records) return std::nullopt;
  page.jobs.reserve(records->size());
  for (const JobRecord& r : *records) page.jobs.push_back(snapshot(r));
  return page;
}

std::size_t ReplicaJobManager::job_count() const { return total_gauge_; }

JobQueue::DeleteOutcome ReplicaJobManager::cancel_or_remove(const std::string& id,
                                                            JobSnapshot* cancelled_job) {
  try {
    // One connection for the DELETE's statements: it waits for the pool once.
    const ReadLease store = reads();
    const std::optional<JobRecord> record = store->get(id);
    if (!record) return DeleteOutcome::not_found;
    if (!is_finished(record->status)) {
      switch (store->cancel(id, options_.replica_id, "cancelled by DELETE before it started")) {
        case CancelOutcome::not_found:
          return DeleteOutcome::not_found;
        case CancelOutcome::cancelled: {
          const auto now = store->get(id);
          if (cancelled_job && now) *cancelled_job = {*now, std::nullopt};
          if (on_finished_) on_finished_("cancelled", 0.0);
          return DeleteOutcome::cancelled;
        }
        case CancelOutcome::requested: {
          // Running here: stop at the fit's next progress report rather than the next renewal.
          {
            std::lock_guard<std::mutex> lock(mutex_);
            if (const auto it = running_.find(id); it != running_.end()) {
              it->second.cancel_requested = true;
            }
          }
          if (cancelled_job) {
            *cancelled_job = snapshot(*record);
            cancelled_job->record.status = JobStatus::cancelled;
          }
          return DeleteOutcome::cancelled;
        }
        case CancelOutcome::finished:
          break;  // finished meanwhile: removed below, as a DELETE of a finished job is
      }
    }
    finished_.forget(id);
    return store->remove(id) ? DeleteOutcome::removed : DeleteOutcome::not_found;
  } catch (const PostgresError& e) {
    note_outage(e.what());
    throw database_unavailable(e);
  }
}

std::optional<JobSnapshot> ReplicaJobManager::wait_finished(
    const std::string& id, std::chrono::milliseconds timeout) const {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  std::optional<JobSnapshot> last;
  while (true) {
    try {
      const auto record = reads()->get(id);
      if (!record) return std::nullopt;
      last = snapshot(*record);
    } catch (const PostgresError& e) {
      note_outage(e.what());
      return last;
    }
    if (is_finished(last->record.status)) return last;
    std::unique_lock<std::mutex> lock(mutex_);
    if (waiters_released_ || std::chrono::steady_clock::now() >= deadline) return last;
    changed_.wait_until(lock, std::min(deadline, std::chrono::steady_clock::now() + kWaitPoll));
    if (waiters_released_) return last;
  }
}

std::optional<std::string> ReplicaJobManager::result_json(const std::string& id) const {
  try {
    return reads()->load_result(id);
  } catch (const PostgresError& e) {
    note_outage(e.what());
    throw database_unavailable(e);
  }
}

std::optional<std::string> ReplicaJobManager::plot_view(const std::string& id) const {
  try {
    return reads()->load_plot_view(id);
  } catch (const PostgresError& e) {
    note_outage(e.what());
    throw database_unavailable(e);
  }
}

bool ReplicaJobManager::save_plot_view(const std::string& id, const std::string& bytes) {
  try {
    return reads()->save_plot_view(id, bytes);
  } catch (const PostgresError& e) {
    note_outage(e.what());
    throw database_unavailable(e);
  }
}

std::string ReplicaJobManager::upload(const std::string& id) const {
  std::optional<std::string> bytes;
  try {
    bytes = reads()->load_upload(id);
  } catch (const PostgresError& e) {
    note_outage(e.what());
    throw database_unavailable(e);
  }
  if (!bytes) throw ApiError(404, "not-found", "no fit with id '" + id + "'");
  return *bytes;
}

std::size_t ReplicaJobManager::queue_depth() const { return queued_gauge_; }

std::size_t ReplicaJobManager::running_count() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return running_.size();
}

std::optional<std::string> ReplicaJobManager::not_ready_reason() {
  try {
    reads(ReadKind::quick)->ping();
    note_recovered();
    return std::nullopt;
  } catch (const PostgresError& e) {
    note_outage(e.what());
    return std::string("the job database cannot be reached");
  }
}

bool ReplicaJobManager::pause(std::chrono::milliseconds d) const {
  std::unique_lock<std::mutex> lock(mutex_);
  changed_.wait_for(lock, d, [this] { return stopping_; });
  return stopping_;
}

void ReplicaJobManager::note_outage(const std::string& what) const {
  if (!outage_.exchange(true) && on_store_error_) {
    on_store_error_("the job database cannot be reached (" + what +
                    "); answering 503 until it is back");
  }
}

void ReplicaJobManager::note_recovered() const {
  if (outage_.exchange(false) && on_info_) on_info_("the job database answers again");
}

void ReplicaJobManager::heartbeat_loop() {
  const auto interval = std::chrono::milliseconds(
      std::max<long long>(100, static_cast<long long>(options_.lease_seconds * 1000.0 / 3.0)));
  while (!pause(interval)) {
    std::vector<std::string> ids;
    {
      std::lock_guard<std::mutex> lock(mutex_);
      for (const auto& [id, run] : running_) {
        if (!run.lease_lost) ids.push_back(id);
      }
    }
    for (const std::string& id : ids) {
      try {
        const std::optional<bool> cancel =
            heartbeats_->renew(id, options_.replica_id, options_.lease_seconds);
        std::lock_guard<std::mutex> lock(mutex_);
        const auto it = running_.find(id);
        if (it == running_.end()) continue;
        if (!cancel) {
          it->second.lease_lost = true;
        } else if (*cancel) {
          it->second.cancel_requested = true;
        }
      } catch (const PostgresError& e) {
        // Tried again at the next tick; a lease that expires meanwhile is lost then.
        note_outage(e.what());
      }
    }
    try {
      const auto counts = heartbeats_->counts();
      queued_gauge_ = counts.queued;
      total_gauge_ = counts.total;
    } catch (const PostgresError& e) {
      note_outage(e.what());
    }
  }
}

void ReplicaJobManager::worker_loop(PostgresJobStore& store) {
  lower_worker_priority();
  while (true) {
    std::uint64_t generation = 0;
    {
      std::lock_guard<std::mutex> lock(mutex_);
      if (stopping_) return;
      generation = wake_generation_;
    }
    std::optional<JobRecord> claimed;
    try {
      claimed = store.claim(options_.replica_id, options_.lease_seconds);
    } catch (const PostgresError& e) {
      note_outage(e.what());
      if (pause(options_.poll_interval)) return;
      continue;
    }
    if (claimed) {
      run_claimed(store, *claimed);
      continue;
    }
    // Idle: wait for the poll interval, or less when this replica accepted a job meanwhile.
    std::unique_lock<std::mutex> lock(mutex_);
    changed_.wait_for(lock, options_.poll_interval,
                      [&] { return stopping_ || wake_generation_ != generation; });
  }
}

void ReplicaJobManager::run_claimed(PostgresJobStore& store, const JobRecord& record) {
  const std::string& id = record.id;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    running_[id].progress = JobProgress{"starting", 0, 0, std::numeric_limits<double>::quiet_NaN(), 0.0};
  }
  changed_.notify_all();
  auto forget = [&] {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      running_.erase(id);
    }
    changed_.notify_all();
  };

  JobUpload upload;
  bool cancel_first = false;
  try {
    // A DELETE may have flagged it while its previous owner ran it.
    const std::optional<bool> cancel = store.renew(id, options_.replica_id, options_.lease_seconds);
    if (!cancel) {
      forget();
      return;
    }
    cancel_first = *cancel;
    if (!cancel_first) {
      auto bytes = store.load_upload(id);
      if (!bytes) {  // deleted since the claim
        forget();
        return;
      }
      upload.bytes = std::move(*bytes);
    }
  } catch (const PostgresError& e) {
    // Nothing was done: the lease expires and the job is claimed again.
    note_outage(e.what());
    forget();
    return;
  }

  const auto started = std::chrono::steady_clock::now();
  const JobProgressSink sink = [this, &id](const JobProgress& progress) {
    std::lock_guard<std::mutex> lock(mutex_);
    Running& run = running_.at(id);
    run.progress = progress;
    return !(run.cancel_requested || run.lease_lost || stopping_);
  };
  FitOutcome outcome;
  std::string error;
  bool interrupted = cancel_first;
  if (!cancel_first) {
    try {
      outcome = runner_(record, upload, sink);
    } catch (const Cancelled&) {
      interrupted = true;
    } catch (const std::exception& e) {
      error = e.what();
    }
  }
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  Running state;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    state = running_.at(id);
  }
  if (state.lease_lost) {
    if (on_info_) on_info_("job " + id + ": lease lost; another replica runs it");
    forget();
    return;
  }
  if (interrupted && !state.cancel_requested && !cancel_first) {
    // Stopping: give the job back now rather than after the lease expires.
    try {
      store.release(id, options_.replica_id);
    } catch (const PostgresError& e) {
      note_outage(e.what());
    }
    forget();
    return;
  }
  JobStatus status = JobStatus::succeeded;
  std::optional<std::string> result;
  if (interrupted) {
    status = JobStatus::cancelled;
    error = "cancelled by DELETE while running";
  } else if (!error.empty()) {
    status = JobStatus::failed;
  } else if (outcome.fit_failed) {
    status = JobStatus::failed;
    error = outcome.reason.empty() ? "the fit failed" : outcome.reason;
    result = outcome.result_json;
  } else {
    result = outcome.result_json;
  }
  const bool written = finish(store, id, &status, result, error, outcome.plot_view);
  forget();
  if (written && on_finished_) on_finished_(to_string(status), seconds);
}

bool ReplicaJobManager::finish(PostgresJobStore& store, const std::string& id, JobStatus* status,
                               const std::optional<std::string>& result_json,
                               const std::string& error, const std::string& plot_view) {
  const JobStatus requested = *status;  // a failed attempt may have set *status already
  while (true) {
    try {
      const CompleteOutcome outcome =
          store.complete(id, options_.replica_id, requested, result_json, error, status, plot_view);
      note_recovered();
      if (outcome == CompleteOutcome::completed) return true;
      if (on_info_) on_info_("job " + id + ": result not written (" + to_string(outcome) + ")");
      return false;
    } catch (const PostgresError& e) {
      note_outage(e.what());
      // Why retried: the fit is done and its lease may outlive the outage. Stopping gives up;
      // the lease then expires and another replica runs the fit again.
      if (pause(kFinishRetry)) {
        if (on_store_error_) {
          on_store_error_("job " + id + ": stopping before its result could be written; it runs again");
        }
        return false;
      }
    }
  }
}

}  // namespace brdfmap::service
