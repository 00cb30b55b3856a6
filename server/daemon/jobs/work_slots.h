// WorkSlots: a bound on how many CPU- and memory-heavy requests (renders, plots, reconstructed
// tables) run at once. Connection threads are many because slow clients hold them; if each could
// start a render, memory and latency would grow with the number of connections (measured under a
// 64-client mix: peak RSS 940 MiB with 64 threads rendering at once). With a few slots the heavy
// requests queue for a slot while cheap ones (status, evaluate, lists) keep their own threads.
#pragma once

#include <chrono>
#include <condition_variable>
#include <functional>
#include <mutex>
#include <optional>

namespace brdfmap::service {

class WorkSlots {
 public:
  /// `slots` >= 1 requests may hold a slot at once. `after_release`, when set, runs after every
  /// release, outside the lock, on the releasing thread (the daemon returns the freed heap to
  /// the system there).
  explicit WorkSlots(int slots, std::function<void()> after_release = {});

  /// Holds one slot until destroyed.
  class Lease {
   public:
    Lease(Lease&& other) noexcept : owner_(other.owner_) { other.owner_ = nullptr; }
    Lease(const Lease&) = delete;
    Lease& operator=(const Lease&) = delete;
    Lease& operator=(Lease&&) = delete;
    ~Lease();

   private:
    friend class WorkSlots;
    explicit Lease(WorkSlots* owner) : owner_(owner) {}
    WorkSlots* owner_;
  };

  /// A slot, waiting at most `wait` for one; nothing when none came free in time.
  std::optional<Lease> acquire(std::chrono::milliseconds wait);
  /// The same, but `gone()` is asked every `poll` while waiting (outside the lock); when it
  /// says the slot is no longer wanted, nothing is returned at once.
  std::optional<Lease> acquire(std::chrono::milliseconds wait, const std::function<bool()>& gone,
                               std::chrono::milliseconds poll);

  int capacity() const { return capacity_; }
  int in_use() const;
  /// Requests waiting for a slot now.
  int waiting() const;

 private:
  void release();

  const int capacity_;
  const std::function<void()> after_release_;
  mutable std::mutex mutex_;
  std::condition_variable freed_;
  int in_use_ = 0;
  int waiting_ = 0;
};

}  // namespace brdfmap::service
