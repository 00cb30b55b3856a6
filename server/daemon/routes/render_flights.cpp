#include "daemon/routes/render_flights.h"

#include <condition_variable>

namespace brdfmap::service {

/// One key being made and what its followers learn of it.
struct RenderFlights::Flight {
  std::mutex mutex;
  std::condition_variable ended;
  bool done = false;
  bool share = false;  ///< the outcome holds for the followers (false: they try again)
  Rendered value;
  std::exception_ptr error;
};

RenderFlights::Rendered RenderFlights::run(
    const std::string& key, const std::function<Rendered()>& make,
    const std::function<bool(const std::exception_ptr&)>& shared,
    const std::function<bool()>& gone, std::chrono::milliseconds poll) {
  for (;;) {
    std::shared_ptr<Flight> flight;
    bool leader = false;
    {
      std::lock_guard<std::mutex> lock(mutex_);
      auto& slot = flights_[key];
      if (!slot) {
        slot = std::make_shared<Flight>();
        leader = true;
      } else {
        ++waiting_;
      }
      flight = slot;
    }
    if (leader) {
      Rendered value;
      std::exception_ptr error;
      try {
        value = make();
      } catch (...) {
        error = std::current_exception();
      }
      bool share = true;
      if (error && shared) {
        try {
          share = shared(error);
        } catch (...) {
          share = true;  // a judge that cannot tell must not leave the followers waiting
        }
      }
      {
        // Out of the table first: a request arriving from now on misses this flight and finds
        // the bytes in the cache (make put them there) or starts a new one.
        std::lock_guard<std::mutex> lock(mutex_);
        flights_.erase(key);
      }
      {
        std::lock_guard<std::mutex> lock(flight->mutex);
        flight->done = true;
        flight->share = share;
        flight->value = value;
        flight->error = error;
      }
      flight->ended.notify_all();
      if (error) std::rethrow_exception(error);
      return value;
    }
    std::unique_lock<std::mutex> lock(flight->mutex);
    bool left = false;
    while (!left && !flight->ended.wait_for(lock, poll, [&] { return flight->done; })) {
      lock.unlock();
      left = gone && gone();
      lock.lock();
      left = left && !flight->done;
    }
    const bool share = flight->share;
    const Rendered value = flight->value;
    const std::exception_ptr error = flight->error;
    lock.unlock();
    {
      std::lock_guard<std::mutex> count_lock(mutex_);
      --waiting_;
      if (!left && share) ++joined_;
    }
    if (left) throw FlightAbandoned("the client closed its connection while the render it waited for ran");
    if (!share) continue;  // the leader's client left: one of us renders instead
    if (error) std::rethrow_exception(error);
    return value;
  }
}

std::size_t RenderFlights::in_flight() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return flights_.size();
}

std::size_t RenderFlights::waiting() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return waiting_;
}

std::size_t RenderFlights::joined() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return joined_;
}

}  // namespace brdfmap::service
