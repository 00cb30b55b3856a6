#include "daemon/job_manager.h"

#include <algorithm>

#include "daemon/problem.h"
#include "math/errors.h"

namespace brdfmap::service {

JobManager::JobManager(JobStore& store, int workers, int queue_size, FitRunner runner,
                       FinishObserver on_finished)
    : store_(store),
      worker_count_(std::max(0, workers)),
      queue_size_(static_cast<std::size_t>(std::max(0, queue_size))),
      runner_(std::move(runner)),
      on_finished_(std::move(on_finished)) {}

JobManager::~JobManager() { stop(); }

std::vector<std::string> JobManager::start() {
  std::vector<std::string> problems;
  std::vector<JobRecord> records = store_.load_all(&problems);
  // Creation order, so re-queued jobs run in the order they were accepted.
  std::sort(records.begin(), records.end(), [](const JobRecord& a, const JobRecord& b) {
    return a.created_at != b.created_at ? a.created_at < b.created_at : a.id < b.id;
  });
  {
    std::lock_guard<std::mutex> lock(mutex_);
    for (JobRecord& record : records) {
      if (!is_finished(record.status)) {
        // Why: a job found running was interrupted (stop or crash); it runs again from its
        // stored upload. Re-queued jobs may exceed queue_size: they were already accepted.
        record.status = JobStatus::queued;
        record.started_at.clear();
        queue_.push_back(record.id);
      }
      if (!record.idempotency_key.empty()) idempotency_[record.idempotency_key] = record.id;
      jobs_[record.id] = Job{record, std::nullopt, false};
    }
    stopping_ = false;
    waiters_released_ = false;
  }
  for (int i = 0; i < worker_count_; ++i) threads_.emplace_back([this] { worker_loop(); });
  return problems;
}

JobManager::Submitted JobManager::submit(JobRecord record, const std::string& upload) {
  std::lock_guard<std::mutex> submit_lock(submit_mutex_);
  {
    std::lock_guard<std::mutex> lock(mutex_);
    if (stopping_) {
      throw ApiError(503, "stopping", "the service is stopping; retry shortly",
                     {{"Retry-After", "5"}});
    }
    if (!record.idempotency_key.empty()) {
      const auto it = idempotency_.find(record.idempotency_key);
      if (it != idempotency_.end()) {
        const auto job = jobs_.find(it->second);
        if (job != jobs_.end()) {
          if (job->second.record.request_hash != record.request_hash) {
            throw ApiError(422, "idempotency-key-reused",
                           "Idempotency-Key '" + record.idempotency_key +
                               "' was used for job " + it->second +
                               " with a different body or options");
          }
          return {JobSnapshot{job->second.record, job->second.progress}, true};
        }
      }
    }
    if (queue_.size() >= queue_size_) {
      throw ApiError(503, "queue-full",
                     "the fit queue is full (" + std::to_string(queue_size_) +
                         " jobs waiting); retry later",
                     {{"Retry-After", "5"}});
    }
  }
  record.id = new_job_id();
  record.status = JobStatus::queued;
  record.created_at = now_rfc3339();
  // The acknowledgement point: once job.json is durable the job survives any crash.
  try {
    store_.create(record, upload);
  } catch (const std::runtime_error&) {
    // Why 507: a full (or read-only) data directory is the server's storage, not the client's
    // request; the half-written folder goes (nothing was acknowledged) and stored jobs stay.
    try {
      store_.remove(record.id);
    } catch (const std::exception&) {
    }
    throw ApiError(507, "insufficient-storage",
                   "the data directory cannot store the upload (disk full or not writable); "
                   "nothing was accepted, retry later",
                   {{"Retry-After", "60"}});
  }
  std::lock_guard<std::mutex> lock(mutex_);
  jobs_[record.id] = Job{record, std::nullopt, false};
  if (!record.idempotency_key.empty()) idempotency_[record.idempotency_key] = record.id;
  queue_.push_back(record.id);
  work_.notify_one();
  changed_.notify_all();
  return {JobSnapshot{record, std::nullopt}, false};
}

std::optional<JobSnapshot> JobManager::get(const std::string& id) const {
  std::lock_guard<std::mutex> lock(mutex_);
  const auto it = jobs_.find(id);
  if (it == jobs_.end()) return std::nullopt;
  return JobSnapshot{it->second.record, it->second.progress};
}

std::vector<JobSnapshot> JobManager::list() const {
  std::vector<JobSnapshot> all;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    for (const auto& [id, job] : jobs_) all.push_back({job.record, job.progress});
  }
  std::sort(all.begin(), all.end(), [](const JobSnapshot& a, const JobSnapshot& b) {
    return a.record.created_at != b.record.created_at ? a.record.created_at > b.record.created_at
                                                      : a.record.id > b.record.id;
  });
  return all;
}

JobManager::DeleteOutcome JobManager::cancel_or_remove(const std::string& id,
                                                       JobSnapshot* cancelled_job) {
  std::unique_lock<std::mutex> lock(mutex_);
  const auto it = jobs_.find(id);
  if (it == jobs_.end()) return DeleteOutcome::not_found;
  Job& job = it->second;
  if (is_finished(job.record.status)) {
    const std::string key = job.record.idempotency_key;
    jobs_.erase(it);
    if (!key.empty()) idempotency_.erase(key);
    lock.unlock();
    store_.remove(id);
    changed_.notify_all();
    return DeleteOutcome::removed;
  }
  if (job.record.status == JobStatus::queued) {
    queue_.erase(std::remove(queue_.begin(), queue_.end(), id), queue_.end());
    job.record.status = JobStatus::cancelled;
    job.record.finished_at = now_rfc3339();
    job.record.error = "cancelled by DELETE before it started";
    const JobRecord record = job.record;
    if (cancelled_job) *cancelled_job = {record, std::nullopt};
    lock.unlock();
    persist(record);
    changed_.notify_all();
    if (on_finished_) on_finished_("cancelled", 0.0);
    return DeleteOutcome::cancelled;
  }
  // Running: the worker sees the flag at the fit's next progress report and finishes the
  // job as cancelled; the answer already says so.
  job.cancel_requested = true;
  if (cancelled_job) {
    *cancelled_job = {job.record, job.progress};
    cancelled_job->record.status = JobStatus::cancelled;
  }
  return DeleteOutcome::cancelled;
}

std::optional<JobSnapshot> JobManager::wait_finished(const std::string& id,
                                                     std::chrono::milliseconds timeout) const {
  std::unique_lock<std::mutex> lock(mutex_);
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  while (true) {
    const auto it = jobs_.find(id);
    if (it == jobs_.end()) return std::nullopt;
    if (is_finished(it->second.record.status) || waiters_released_ ||
        changed_.wait_until(lock, deadline) == std::cv_status::timeout) {
      const auto again = jobs_.find(id);
      if (again == jobs_.end()) return std::nullopt;
      return JobSnapshot{again->second.record, again->second.progress};
    }
  }
}

std::optional<std::string> JobManager::result_json(const std::string& id) const {
  return store_.load_result(id);
}

std::string JobManager::upload(const std::string& id) const { return store_.load_upload(id); }

void JobManager::release_waiters() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    waiters_released_ = true;
  }
  changed_.notify_all();
}

void JobManager::stop() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stopping_ = true;
  }
  work_.notify_all();
  for (auto& thread : threads_) {
    if (thread.joinable()) thread.join();
  }
  threads_.clear();
}

std::size_t JobManager::queue_depth() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return queue_.size();
}

std::size_t JobManager::running_count() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return running_;
}

void JobManager::persist(const JobRecord& record) {
  try {
    store_.save_record(record);
  } catch (const std::exception&) {
    // Why swallowed: the in-memory state stays right and is served; the next successful
    // save (or a re-run after restart) repairs the file. Readiness reports the store.
  }
}

void JobManager::worker_loop() {
  while (true) {
    std::string id;
    {
      std::unique_lock<std::mutex> lock(mutex_);
      work_.wait(lock, [this] { return stopping_ || !queue_.empty(); });
      if (stopping_) return;
      id = queue_.front();
      queue_.pop_front();
    }
    run_one(id);
  }
}

void JobManager::run_one(const std::string& id) {
  JobRecord record;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    Job& job = jobs_.at(id);
    job.record.status = JobStatus::running;
    job.record.started_at = now_rfc3339();
    job.record.attempts += 1;
    job.progress = JobProgress{"starting", 0, 0, 0.0, 0.0};
    record = job.record;
    ++running_;
  }
  persist(record);
  changed_.notify_all();

  const auto started = std::chrono::steady_clock::now();
  const JobProgressSink sink = [this, &id](const JobProgress& progress) {
    std::lock_guard<std::mutex> lock(mutex_);
    Job& job = jobs_.at(id);
    job.progress = progress;
    return !(job.cancel_requested || stopping_);
  };

  FitOutcome outcome;
  std::string error;
  bool cancelled = false;
  try {
    outcome = runner_(record, store_.load_upload(id), sink);
  } catch (const Cancelled&) {
    cancelled = true;
  } catch (const std::exception& e) {
    error = e.what();
  }
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();

  bool interrupted = false;
  if (!cancelled && error.empty()) {
    try {
      store_.save_result(id, outcome.result_json);
    } catch (const std::exception& e) {
      error = std::string("cannot store the result: ") + e.what();
    }
  }
  std::string label;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    Job& job = jobs_.at(id);
    --running_;
    job.progress.reset();
    if (cancelled && !job.cancel_requested) {
      // Interrupted by stop(): back to queued, so the next start runs it again.
      interrupted = true;
      job.record.status = JobStatus::queued;
      job.record.started_at.clear();
    } else if (job.cancel_requested) {
      // Also when the fit finished before it saw the flag: the DELETE answer said cancelled.
      job.record.status = JobStatus::cancelled;
      job.record.error = "cancelled by DELETE while running";
    } else if (!error.empty()) {
      job.record.status = JobStatus::failed;
      job.record.error = error;
    } else if (outcome.fit_failed) {
      job.record.status = JobStatus::failed;
      job.record.error = outcome.reason.empty() ? "the fit failed" : outcome.reason;
    } else {
      job.record.status = JobStatus::succeeded;
    }
    if (!interrupted) {
      job.record.finished_at = now_rfc3339();
      job.record.duration_seconds = seconds;
    }
    label = to_string(job.record.status);
    record = job.record;
  }
  persist(record);
  changed_.notify_all();
  if (!interrupted && on_finished_) on_finished_(label, seconds);
}

}  // namespace brdfmap::service
