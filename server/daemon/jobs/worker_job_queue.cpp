#include "daemon/jobs/worker_job_queue.h"

#include "daemon/jobs/thread_priority.h"

#include <utility>

namespace brdfmap::service {

namespace {
// How far a fit worker thread's nice value lies above the HTTP threads' (19 at most).
constexpr int kWorkerNice = 10;
}  // namespace

WorkerJobQueue::WorkerJobQueue(FitRunner runner, FinishObserver on_finished,
                               StoreErrorLog on_store_error)
    : runner_(std::move(runner)),
      on_finished_(std::move(on_finished)),
      on_store_error_(std::move(on_store_error)) {}

void WorkerJobQueue::release_waiters() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    waiters_released_ = true;
  }
  changed_.notify_all();
}

void WorkerJobQueue::stop() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stopping_ = true;
  }
  wake_workers();
  for (auto& thread : threads_) {
    if (thread.joinable()) thread.join();
  }
  threads_.clear();
}

void WorkerJobQueue::wake_workers() { changed_.notify_all(); }

void WorkerJobQueue::lower_worker_priority() {
  // Below the HTTP threads (and the replicas' heartbeat thread) in the scheduler, so a status
  // request is answered and a lease renewed on time while every worker computes (Linux: the
  // nice value is per thread). If the call fails the worker keeps the normal priority, which
  // is only slower to answer beside.
  (void)lower_thread_priority(kWorkerNice);
}

}  // namespace brdfmap::service
