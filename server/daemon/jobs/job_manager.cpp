#include "daemon/jobs/job_manager.h"

#include <algorithm>
#include <limits>

#include "daemon/http/problem.h"
#include "math/errors.h"
#include "table/brdf_table.h"

namespace brdfmap::service {

JobManager::JobManager(JobStore& store, int workers, int queue_size, FitRunner runner,
                       FinishObserver on_finished, StoreErrorLog on_store_error)
    : WorkerJobQueue(std::move(runner), std::move(on_finished), std::move(on_store_error)),
      store_(store),
      worker_count_(std::max(0, workers)),
      queue_size_(static_cast<std::size_t>(std::max(0, queue_size))) {}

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
      Job job;
      job.record = record;
      newest_first_.emplace(record.created_at, record.id);
      jobs_[record.id] = std::move(job);
    }
    stopping_ = false;
    waiters_released_ = false;
  }
  for (int i = 0; i < worker_count_; ++i) threads_.emplace_back([this] { worker_loop(); });
  return problems;
}

JobManager::Submitted JobManager::submit(JobRecord record, const std::string& upload,
                                        std::shared_ptr<const BrdfTable> parsed) {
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
    // create() removes its half-written folder itself on every error (nothing acknowledged).
    store_.create(record, upload);
  } catch (const std::runtime_error& e) {
    // Why 507: a full (or read-only) data directory is the server's storage, not the client's
    // request; stored jobs stay as they are.
    if (on_store_error_) on_store_error_("new job " + record.id + ": cannot store it: " + e.what());
    throw ApiError(507, "insufficient-storage",
                   "the data directory cannot store the upload (disk full or not writable); "
                   "nothing was accepted, retry later",
                   {{"Retry-After", "60"}});
  }
  std::lock_guard<std::mutex> lock(mutex_);
  Job job;
  job.record = record;
  // Why a budget: every queued job kept its parsed table until a worker ran it, so a queue of
  // large uploads held them all (8 uploads of 60 MiB of CSV, one worker: 631 MiB still resident
  // 10 s after; a full queue of 64 MERL files would hold some 6 GB). Past the budget the worker
  // parses the stored upload when it starts the job, as after a restart.
  if (parsed) {
    const auto bytes_of = [](const BrdfTable& t) { return t.samples.size() * sizeof(BrdfSample); };
    std::size_t held = bytes_of(*parsed);
    for (const std::string& queued : queue_) {
      const auto it = jobs_.find(queued);
      if (it != jobs_.end() && it->second.parsed) held += bytes_of(*it->second.parsed);
    }
    if (held > kQueuedTablesBudget) parsed.reset();
  }
  job.parsed = std::move(parsed);
  newest_first_.emplace(record.created_at, record.id);
  jobs_[record.id] = std::move(job);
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

std::optional<JobPage> JobManager::list_page(const std::string& status, const std::string& after,
                                             std::size_t limit) const {
  std::lock_guard<std::mutex> lock(mutex_);
  auto next = newest_first_.begin();
  if (!after.empty()) {
    const auto cursor = jobs_.find(after);
    if (cursor == jobs_.end()) return std::nullopt;
    next = newest_first_.upper_bound({cursor->second.record.created_at, after});
  }
  JobPage page;
  for (; next != newest_first_.end(); ++next) {
    const Job& job = jobs_.at(next->second);
    if (!status.empty() && status != to_string(job.record.status)) continue;
    if (page.jobs.size() >= limit) {
      page.more = true;
      break;
    }
    page.jobs.push_back({job.record, job.progress});
  }
  return page;
}

std::size_t JobManager::job_count() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return jobs_.size();
}

std::shared_ptr<std::mutex> JobManager::io_mutex(const std::string& id) const {
  std::lock_guard<std::mutex> lock(mutex_);
  const auto it = jobs_.find(id);
  return it == jobs_.end() ? nullptr : it->second.io;
}

namespace {

ApiError delete_not_stored(const std::string& id, const std::string& what) {
  return ApiError(507, "insufficient-storage",
                  "fit " + id + " could not be " + what +
                      ": the data directory is not writable (disk full or read-only); the fit is "
                      "unchanged, retry later",
                  {{"Retry-After", "60"}});
}

}  // namespace

JobManager::DeleteOutcome JobManager::cancel_or_remove(const std::string& id,
                                                       JobSnapshot* cancelled_job) {
  const auto io = io_mutex(id);
  if (!io) return DeleteOutcome::not_found;
  // Why the job's own mutex: a concurrent DELETE, or the worker saving the fit's final status,
  // must not write this job's files between our decision and our write.
  std::lock_guard<std::mutex> io_lock(*io);
  std::unique_lock<std::mutex> lock(mutex_);
  auto it = jobs_.find(id);
  if (it == jobs_.end() || it->second.io != io) return DeleteOutcome::not_found;  // removed meanwhile
  Job& job = it->second;
  if (is_finished(job.record.status)) {
    lock.unlock();
    try {
      store_.remove(id);
    } catch (const std::runtime_error& e) {
      if (on_store_error_) on_store_error_("job " + id + ": cannot remove it: " + e.what());
      throw delete_not_stored(id, "removed");
    }
    lock.lock();
    it = jobs_.find(id);
    if (it != jobs_.end()) {
      const std::string key = it->second.record.idempotency_key;
      newest_first_.erase({it->second.record.created_at, id});
      jobs_.erase(it);
      if (!key.empty()) {
        const auto k = idempotency_.find(key);
        if (k != idempotency_.end() && k->second == id) idempotency_.erase(k);
      }
    }
    lock.unlock();
    changed_.notify_all();
    return DeleteOutcome::removed;
  }
  if (job.record.status == JobStatus::queued || job.stalled) {
    // Stored first; only then is it cancelled in memory (and out of the queue). A worker that
    // took it from the queue meanwhile waits for `io` and then sees it is no longer queued.
    JobRecord record = job.record;
    record.status = JobStatus::cancelled;
    record.finished_at = now_rfc3339();
    record.error = job.stalled ? "cancelled by DELETE (its last run's status was never stored)"
                               : "cancelled by DELETE before it started";
    lock.unlock();
    if (!persist(record, "cannot store its cancellation")) throw delete_not_stored(id, "cancelled");
    lock.lock();
    it = jobs_.find(id);
    if (it != jobs_.end()) {
      it->second.record = record;
      it->second.stalled = false;
      it->second.progress.reset();
      // Why: the parsed upload was kept for the run that will now never come; a cancelled job
      // stays listed until a second DELETE, and its table (~100 KB for a small upload, 80 MB
      // for a MERL file) must not stay with it.
      it->second.parsed.reset();
    }
    queue_.erase(std::remove(queue_.begin(), queue_.end(), id), queue_.end());
    lock.unlock();
    if (cancelled_job) *cancelled_job = {record, std::nullopt};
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
  // Under the job's mutex: a DELETE removing the files right now finishes first, and then the
  // job is gone (nullopt) rather than half there.
  const auto io = io_mutex(id);
  if (!io) return std::nullopt;
  std::lock_guard<std::mutex> io_lock(*io);
  if (io_mutex(id) != io) return std::nullopt;
  return store_.load_result(id);
}

std::optional<std::string> JobManager::plot_view(const std::string& id) const {
  const auto io = io_mutex(id);
  if (!io) return std::nullopt;
  std::lock_guard<std::mutex> io_lock(*io);
  if (io_mutex(id) != io) return std::nullopt;
  return store_.load_plot_view(id);
}

bool JobManager::save_plot_view(const std::string& id, const std::string& bytes) {
  const auto io = io_mutex(id);
  if (!io) return false;
  // Under the job's mutex: a DELETE removes the folder either before (nothing is written) or
  // after (the file goes with it).
  std::lock_guard<std::mutex> io_lock(*io);
  {
    std::lock_guard<std::mutex> lock(mutex_);
    const auto it = jobs_.find(id);
    if (it == jobs_.end() || it->second.io != io || it->second.record.status != JobStatus::succeeded) return false;
  }
  store_.save_plot_view(id, bytes);
  return true;
}

std::string JobManager::upload(const std::string& id) const {
  const auto io = io_mutex(id);
  if (io) {
    std::lock_guard<std::mutex> io_lock(*io);
    if (io_mutex(id) == io) return store_.load_upload(id);
  }
  throw ApiError(404, "not-found", "no fit with id '" + id + "'");
}

void JobManager::wake_workers() { work_.notify_all(); }

std::size_t JobManager::queue_depth() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return queue_.size();
}

std::size_t JobManager::running_count() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return running_;
}

std::optional<std::string> JobManager::not_ready_reason() {
  if (!store_.writable()) return std::string("the data directory is not writable");
  return std::nullopt;
}

bool JobManager::persist(const JobRecord& record, const char* what) {
  try {
    store_.save_record(record);
    return true;
  } catch (const std::exception& e) {
    if (on_store_error_) on_store_error_("job " + record.id + ": " + what + ": " + e.what());
    return false;
  }
}

void JobManager::worker_loop() {
  lower_worker_priority();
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
  const auto io = io_mutex(id);
  if (!io) return;  // removed after it was taken from the queue
  JobRecord record;
  JobUpload upload;
  {
    std::lock_guard<std::mutex> io_lock(*io);
    {
      std::lock_guard<std::mutex> lock(mutex_);
      const auto it = jobs_.find(id);
      // Cancelled (by a DELETE that held `io`) after the worker took it from the queue.
      if (it == jobs_.end() || it->second.record.status != JobStatus::queued) return;
      Job& job = it->second;
      job.record.status = JobStatus::running;
      job.record.started_at = now_rfc3339();
      job.record.attempts += 1;
      job.progress = JobProgress{"starting", 0, 0, std::numeric_limits<double>::quiet_NaN(), 0.0};
      record = job.record;
      // Why moved out: the table is needed for this run only; an interrupted run parses again.
      upload.parsed = std::move(job.parsed);
      ++running_;
    }
    // Why run even when this save fails: job.json then still says queued, and a restart runs
    // the job again, which is what "running" would have caused too; the final save decides.
    persist(record, "cannot store that it started");
  }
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
    if (!upload.parsed) upload.bytes = store_.load_upload(id);
    outcome = runner_(record, upload, sink);
  } catch (const Cancelled&) {
    cancelled = true;
  } catch (const std::exception& e) {
    error = e.what();
  }
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();

  bool interrupted = false;
  if (!cancelled && error.empty()) {
    // The plot view first: a result.json on disk has its view beside it (a crash in between
    // runs the fit again, which writes both again). Without it the plots parse the upload.
    if (!outcome.plot_view.empty()) {
      try {
        store_.save_plot_view(id, outcome.plot_view);
      } catch (const std::exception& e) {
        if (on_store_error_) on_store_error_("job " + id + ": cannot store its plot view: " + e.what());
      }
    }
    try {
      store_.save_result(id, outcome.result_json);
    } catch (const std::exception& e) {
      error = std::string("cannot store the result: ") + e.what();
    }
  }
  std::string label;
  std::lock_guard<std::mutex> io_lock(*io);
  JobRecord final_record;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    Job& job = jobs_.at(id);  // a running job is never removed (DELETE only flags it)
    final_record = job.record;
    if (cancelled && !job.cancel_requested) {
      // Interrupted by stop(): back to queued, so the next start runs it again.
      interrupted = true;
      final_record.status = JobStatus::queued;
      final_record.started_at.clear();
    } else if (job.cancel_requested) {
      // Also when the fit finished before it saw the flag: the DELETE answer said cancelled.
      final_record.status = JobStatus::cancelled;
      final_record.error = "cancelled by DELETE while running";
    } else if (!error.empty()) {
      final_record.status = JobStatus::failed;
      final_record.error = error;
    } else if (outcome.fit_failed) {
      final_record.status = JobStatus::failed;
      final_record.error = outcome.reason.empty() ? "the fit failed" : outcome.reason;
    } else {
      final_record.status = JobStatus::succeeded;
    }
    if (!interrupted) {
      final_record.finished_at = now_rfc3339();
      final_record.duration_seconds = seconds;
    }
    label = to_string(final_record.status);
  }
  const bool saved = persist(final_record, interrupted
                                               ? "cannot store that it was interrupted"
                                               : "cannot save its final status");
  {
    std::lock_guard<std::mutex> lock(mutex_);
    Job& job = jobs_.at(id);
    --running_;
    job.progress.reset();
    job.cancel_requested = false;
    if (saved) {
      job.record = final_record;
    } else if (!interrupted) {
      // job.json still says "running" (as `record` was stored): report exactly that, and let
      // the next start run it again. Nothing runs it until then; a DELETE cancels it.
      job.stalled = true;
    }
  }
  changed_.notify_all();
  if (saved && !interrupted && on_finished_) on_finished_(label, seconds);
  if (!saved && !interrupted && on_store_error_) {
    on_store_error_("job " + id + ": the fit ended " + label + " but job.json still says '" +
                    to_string(record.status) + "'; it is reported so and runs again at the next start");
  }
}

}  // namespace brdfmap::service
