// RenderPool: a few dedicated threads, at a lowered scheduling priority, that run the CPU-heavy
// part of responses (previews, plots, reconstructed tables, exports) while the connection
// thread that asked waits. Status reads and lists share the two cores with this work; at the
// same priority a render on every core delayed them (64-client mix: status p99 82-255 ms).
// The nice value is lowered once, when a thread starts: an unprivileged thread can never raise
// it back, so the connection threads themselves must not be lowered, even for a while.
//
// The pool has as many threads as there are render slots (WorkSlots): a request takes its slot
// first (the 503 `busy` bound), so work never queues behind a busy thread for long.
#pragma once

#include <chrono>
#include <condition_variable>
#include <deque>
#include <exception>
#include <functional>
#include <memory>
#include <mutex>
#include <optional>
#include <stdexcept>
#include <thread>
#include <vector>

#include <sys/types.h>

namespace brdfmap::service {

/// Thrown by RenderPool::run when the waiter gave up (its client left) or the pool stopped
/// before the work started.
class RenderAbandoned : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

class RenderPool {
 public:
  /// Starts `threads` >= 1 threads, each raising its own nice value by `nice` (0..19) first,
  /// from the one it started with (thread_priority.h; 19 at most).
  RenderPool(int threads, int nice);
  ~RenderPool();
  RenderPool(const RenderPool&) = delete;
  RenderPool& operator=(const RenderPool&) = delete;

  /// Runs `work` on a pool thread and waits for it, rethrowing what it threw. Every `poll`
  /// while waiting, `gone()` is asked whether the result is still wanted: when it is not, work
  /// not yet started is dropped, work already running finishes unobserved (it must own what it
  /// uses), and RenderAbandoned is thrown.
  template <class Work>
  auto run(Work work, const std::function<bool()>& gone,
           std::chrono::milliseconds poll = std::chrono::milliseconds(50)) -> decltype(work()) {
    using Result = decltype(work());
    auto result = std::make_shared<std::optional<Result>>();
    run_task([result, work = std::move(work)]() mutable { result->emplace(work()); }, gone, poll);
    return std::move(**result);
  }

  /// Stops the threads after the work they are running; work still queued is abandoned
  /// (its waiters get RenderAbandoned). Idempotent.
  void stop();

  int threads() const { return static_cast<int>(threads_.size()); }
  /// The kernel thread ids of the pool's threads (for a check of their priority).
  std::vector<pid_t> thread_ids() const;
  /// Work queued and not yet started.
  std::size_t queued() const;

 private:
  struct Task;
  void run_task(std::function<void()> work, const std::function<bool()>& gone,
                std::chrono::milliseconds poll);
  void thread_main(int nice);

  mutable std::mutex mutex_;
  std::condition_variable queued_changed_;
  std::deque<std::shared_ptr<Task>> queue_;
  std::vector<pid_t> thread_ids_;
  bool stopping_ = false;
  std::vector<std::thread> threads_;
};

}  // namespace brdfmap::service
