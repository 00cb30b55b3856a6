// PriorityLane: a few threads at a lowered scheduling priority, with as many slots, for CPU-heavy
// work that the connection thread asking for it must wait for before it can answer: the parse
// of an upload (POST /v1/fits), which has to succeed before the job is acknowledged, so that a
// bad table still gets its 4xx and nothing acknowledged is refused later.
//
// Why a lane of its own: on the connection threads the parse (about 20 M instructions for the
// 380 KB CSV of bench_service's mix, 82 % of an upload's cost) ran at their normal priority, and
// when 64 clients start at once some six uploads share the two cores with the status reads and
// lists of the burst; the slowest 1 % of status reads all waited in such bursts. At a lowered
// nice value the status reads and lists preempt the parses. The slots bound the parses running
// at once (and so the parsed tables in memory): a caller takes a slot first, waiting at most
// its `wait`, and is refused (LaneBusy, the documented 503 back-pressure) when none came free.
//
// Unlike a render, the work always runs to its end while its caller waits once it has a slot:
// it may use what the caller owns (the request's body). A caller whose client left while it
// waited for a slot gets RenderAbandoned and its work never runs.
#pragma once

#include <chrono>
#include <functional>
#include <memory>
#include <optional>
#include <stdexcept>
#include <utility>
#include <vector>

#include <sys/types.h>

#include "daemon/jobs/render_pool.h"
#include "daemon/jobs/work_slots.h"

namespace brdfmap::service {

/// Thrown by PriorityLane::run when no slot came free within the caller's wait.
class LaneBusy : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

class PriorityLane {
 public:
  /// `threads` >= 1 threads whose nice value lies `nice` (0..19) above the caller's (19 at
  /// most) and as many slots; `after_release` runs after every slot's release (WorkSlots).
  PriorityLane(int threads, int nice, std::function<void()> after_release = {})
      : slots_(threads, std::move(after_release)), pool_(slots_.capacity(), nice) {}

  /// Takes a slot (waiting at most `wait`; `gone()` asked every 100 ms meanwhile), runs `work`
  /// on a lane thread and waits for it to end, rethrowing what it threw. LaneBusy when no slot
  /// came free in time; RenderAbandoned when `gone()` said the client left before a slot came,
  /// or the lane stopped before the work started.
  template <class Work>
  auto run(Work work, std::chrono::milliseconds wait, const std::function<bool()>& gone)
      -> decltype(work()) {
    const std::function<bool()> never = [] { return false; };
    std::optional<WorkSlots::Lease> slot =
        slots_.acquire(wait, gone ? gone : never, std::chrono::milliseconds(100));
    if (!slot && gone && gone()) {
      throw RenderAbandoned("the client closed its connection while its work waited for a slot");
    }
    if (!slot) throw LaneBusy("no slot came free in time");
    // Given back on the lane thread as soon as the work ends.
    auto lease = std::make_shared<WorkSlots::Lease>(std::move(*slot));
    // No `gone` once the slot is taken: the work may refer to what the caller owns.
    return pool_.run([lease = std::move(lease), work = std::move(work)]() mutable { return work(); },
                     {});
  }

  /// Stops the threads after the work they are running (RenderPool::stop). Idempotent.
  void stop() { pool_.stop(); }

  int threads() const { return pool_.threads(); }
  /// The kernel thread ids of the lane's threads (for a check of their priority).
  std::vector<pid_t> thread_ids() const { return pool_.thread_ids(); }
  int in_use() const { return slots_.in_use(); }
  /// Callers waiting for a slot now.
  int waiting() const { return slots_.waiting(); }

 private:
  WorkSlots slots_;
  RenderPool pool_;
};

}  // namespace brdfmap::service
