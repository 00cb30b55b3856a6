#include "daemon/jobs/work_slots.h"

#include <algorithm>

namespace brdfmap::service {

WorkSlots::WorkSlots(int slots, std::function<void()> after_release)
    : capacity_(std::max(1, slots)), after_release_(std::move(after_release)) {}

WorkSlots::Lease::~Lease() {
  if (owner_) owner_->release();
}

std::optional<WorkSlots::Lease> WorkSlots::acquire(std::chrono::milliseconds wait) {
  std::unique_lock<std::mutex> lock(mutex_);
  ++waiting_;
  const bool got = freed_.wait_for(lock, wait, [this] { return in_use_ < capacity_; });
  --waiting_;
  if (!got) return std::nullopt;
  ++in_use_;
  return Lease(this);
}

std::optional<WorkSlots::Lease> WorkSlots::acquire(std::chrono::milliseconds wait,
                                                  const std::function<bool()>& gone,
                                                  std::chrono::milliseconds poll) {
  const auto deadline = std::chrono::steady_clock::now() + wait;
  std::unique_lock<std::mutex> lock(mutex_);
  ++waiting_;
  for (;;) {
    const auto until = std::min(deadline, std::chrono::steady_clock::now() + poll);
    // Why no wake-up is lost while `gone` runs unlocked: the predicate is checked again before
    // the next wait blocks, and a release wakes another waiter if one is blocked.
    if (freed_.wait_until(lock, until, [this] { return in_use_ < capacity_; })) break;
    if (std::chrono::steady_clock::now() >= deadline) {
      --waiting_;
      return std::nullopt;
    }
    lock.unlock();
    const bool left = gone();
    lock.lock();
    if (left) {
      --waiting_;
      return std::nullopt;
    }
  }
  --waiting_;
  ++in_use_;
  return Lease(this);
}

int WorkSlots::in_use() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return in_use_;
}

int WorkSlots::waiting() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return waiting_;
}

void WorkSlots::release() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    --in_use_;
  }
  freed_.notify_one();
  if (after_release_) after_release_();
}

}  // namespace brdfmap::service
