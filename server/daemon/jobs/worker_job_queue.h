// WorkerJobQueue: what both JobQueue implementations (JobManager, ReplicaJobManager) keep alike
// around their fit workers: the callbacks they are given, the lock and the condition every
// state change signals, the stopping and released flags, and the worker threads, with
// release_waiters() and stop() written once over them.
//
// A subclass starts its threads in start(), waits on `changed_` (or a condition of its own,
// woken by wake_workers()) and calls stop() in its own destructor: the base cannot, since the
// subclass's members are gone by then.
#pragma once

#include <condition_variable>
#include <mutex>
#include <thread>
#include <vector>

#include "daemon/jobs/job_queue.h"

namespace brdfmap::service {

class WorkerJobQueue : public JobQueue {
 public:
  /// Wakes every wait_finished() caller now and makes later calls return at once (shutdown:
  /// a request waiting for a fit must not hold up the graceful stop).
  void release_waiters() final;

  /// Sets `stopping_`, wakes the workers (wake_workers()) and joins every thread. Idempotent.
  void stop() final;

 protected:
  WorkerJobQueue(FitRunner runner, FinishObserver on_finished, StoreErrorLog on_store_error);

  /// Wakes threads that wait for work, once `stopping_` is set; by default `changed_`.
  virtual void wake_workers();

  /// Lowers the calling worker thread's priority: fits are batch work, below the HTTP threads.
  static void lower_worker_priority();

  FitRunner runner_;
  FinishObserver on_finished_;
  StoreErrorLog on_store_error_;

  mutable std::mutex mutex_;
  mutable std::condition_variable changed_;  ///< any job changed state, stop, wake-ups
  bool stopping_ = false;
  bool waiters_released_ = false;
  std::vector<std::thread> threads_;
};

}  // namespace brdfmap::service
