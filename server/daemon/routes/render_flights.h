// RenderFlights: one render for concurrent identical cache misses. Before, a preview, plot,
// table or export asked again while its first render waited for a slot or ran was rendered
// again, each request taking a render slot of its own for the same bytes. Now the first request
// of a key (the leader) makes the bytes; the others that miss the cache meanwhile (followers)
// wait for them without taking a slot, and get the leader's bytes or, when it failed, its error.
// The daemon keeps one RenderFlights for images and tables and one for exports (each with its
// own count of shared answers).
//
// One failure is not shared: a leader whose own client left (`shared(error)` false, the
// daemon's 503 client-gone) says nothing about the render, so its followers try again, one of
// them becoming the next leader. A follower whose client leaves gives up at its next poll.
#pragma once

#include <chrono>
#include <cstddef>
#include <exception>
#include <functional>
#include <memory>
#include <mutex>
#include <stdexcept>
#include <string>
#include <unordered_map>

#include "daemon/jobs/work_slots.h"

namespace brdfmap::service {

/// Thrown by RenderFlights::run to a follower whose client left while it waited.
class FlightAbandoned : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

class RenderFlights {
 public:
  /// Rendered bytes and their entity tag, as the render cache keeps them; an export's notes,
  /// and the send slot that bodies too large to be cached hold while any request sends them
  /// (a MERL table's: shared, so the followers send the leader's one buffer under its slot).
  struct Rendered {
    std::shared_ptr<const std::string> bytes;
    std::string etag;
    std::string notes = {};
    std::shared_ptr<WorkSlots::Lease> send_slot = {};
  };

  /// `make()` on this thread when no other caller is making `key` now; otherwise waits for
  /// that caller's outcome (its bytes, or what it threw when `shared(error)` says so; when not,
  /// tries again). While waiting, `gone()` is asked every `poll`; when true, FlightAbandoned.
  /// `make` should look in the cache first: a flight that ended just before may have filled it.
  Rendered run(const std::string& key, const std::function<Rendered()>& make,
               const std::function<bool(const std::exception_ptr&)>& shared,
               const std::function<bool()>& gone,
               std::chrono::milliseconds poll = std::chrono::milliseconds(100));

  /// Keys being made now.
  std::size_t in_flight() const;
  /// Requests waiting for another request's render now.
  std::size_t waiting() const;
  /// Requests that got their bytes (or error) from another request's render, since start.
  std::size_t joined() const;

 private:
  struct Flight;
  mutable std::mutex mutex_;
  std::unordered_map<std::string, std::shared_ptr<Flight>> flights_;
  std::size_t waiting_ = 0;
  std::size_t joined_ = 0;
};

}  // namespace brdfmap::service
