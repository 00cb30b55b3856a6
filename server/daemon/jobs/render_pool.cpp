#include "daemon/jobs/render_pool.h"

#include "daemon/jobs/thread_priority.h"

#include <sys/syscall.h>
#include <unistd.h>

#include <algorithm>

namespace brdfmap::service {

/// One piece of work and what its waiter learns of it.
struct RenderPool::Task {
  std::function<void()> work;
  std::mutex mutex;
  std::condition_variable changed;
  bool started = false;
  bool done = false;
  bool dropped = false;  ///< its waiter left, or the pool stopped, before it started
  std::exception_ptr error;
};

RenderPool::RenderPool(int threads, int nice) {
  const int count = std::max(1, threads);
  threads_.reserve(static_cast<std::size_t>(count));
  for (int i = 0; i < count; ++i) threads_.emplace_back([this, nice] { thread_main(nice); });
  // Why wait: thread_ids() must name every thread (and its lowered priority) once constructed.
  std::unique_lock<std::mutex> lock(mutex_);
  queued_changed_.wait(lock, [&] { return thread_ids_.size() == static_cast<std::size_t>(count); });
}

RenderPool::~RenderPool() { stop(); }

void RenderPool::stop() {
  std::deque<std::shared_ptr<Task>> abandoned;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stopping_ = true;
    abandoned.swap(queue_);
  }
  queued_changed_.notify_all();
  for (const auto& task : abandoned) {
    {
      std::lock_guard<std::mutex> lock(task->mutex);
      task->dropped = true;
    }
    task->changed.notify_all();
  }
  for (auto& thread : threads_) {
    if (thread.joinable()) thread.join();
  }
}

std::vector<pid_t> RenderPool::thread_ids() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return thread_ids_;
}

std::size_t RenderPool::queued() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return queue_.size();
}

void RenderPool::run_task(std::function<void()> work, const std::function<bool()>& gone,
                          std::chrono::milliseconds poll) {
  auto task = std::make_shared<Task>();
  task->work = std::move(work);
  {
    std::lock_guard<std::mutex> lock(mutex_);
    if (stopping_) throw RenderAbandoned("the render threads are stopping");
    queue_.push_back(task);
  }
  queued_changed_.notify_one();
  std::unique_lock<std::mutex> lock(task->mutex);
  while (!task->changed.wait_for(lock, poll, [&] { return task->done || task->dropped; })) {
    if (!gone || !gone()) continue;
    if (!task->started) {
      // Not started: never run it (the worker skips dropped tasks; this one leaves the queue).
      task->dropped = true;
      lock.unlock();
      std::lock_guard<std::mutex> queue_lock(mutex_);
      queue_.erase(std::remove(queue_.begin(), queue_.end(), task), queue_.end());
    }
    throw RenderAbandoned("the client closed its connection while the response was being made");
  }
  if (task->dropped) throw RenderAbandoned("the render threads stopped before the work started");
  if (task->error) std::rethrow_exception(task->error);
}

void RenderPool::thread_main(int nice) {
  // Lowered once, for this thread only, below the connection threads' (thread_priority.h); if
  // the call fails the thread keeps their priority, which only makes renders compete with
  // status reads.
  const auto tid = static_cast<pid_t>(syscall(SYS_gettid));
  (void)lower_thread_priority(nice);
  {
    std::lock_guard<std::mutex> lock(mutex_);
    thread_ids_.push_back(tid);
  }
  queued_changed_.notify_all();
  for (;;) {
    std::shared_ptr<Task> task;
    {
      std::unique_lock<std::mutex> lock(mutex_);
      queued_changed_.wait(lock, [this] { return stopping_ || !queue_.empty(); });
      if (queue_.empty()) return;  // stopping, nothing left to take
      task = std::move(queue_.front());
      queue_.pop_front();
    }
    {
      std::lock_guard<std::mutex> lock(task->mutex);
      if (task->dropped) continue;
      task->started = true;
    }
    std::exception_ptr error;
    try {
      task->work();
    } catch (...) {
      error = std::current_exception();
    }
    // Why here: what the work captured (a render slot's lease, a parsed table) is released on
    // this thread as soon as the work ends, whether or not anyone still waits for it.
    task->work = nullptr;
    {
      std::lock_guard<std::mutex> lock(task->mutex);
      task->error = error;
      task->done = true;
    }
    task->changed.notify_all();
  }
}

}  // namespace brdfmap::service
