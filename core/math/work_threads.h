// Work shared by a few threads that take items from a counter of their own (the renderer's rows,
// the PNG encoder's bands): run_on_threads starts them, joins them and hands back the first
// exception any of them threw. A worker stops at its next item once `stop` is set: by the
// worker itself (a cancelled render) or here, after another worker threw.
#pragma once

#include <algorithm>
#include <atomic>
#include <exception>
#include <mutex>
#include <thread>
#include <vector>

namespace brdfmap {

/// Runs `worker(stop)` on `thread_count` threads (on the calling thread alone when it is 1 or
/// less) and waits for them; rethrows the first exception a worker threw, after setting `stop`
/// for the others.
template <class Worker>
void run_on_threads(int thread_count, std::atomic<bool>& stop, Worker worker) {
  std::exception_ptr failure;
  std::mutex failure_mutex;
  auto guarded = [&]() {
    try {
      worker(stop);
    } catch (...) {
      std::lock_guard<std::mutex> lock(failure_mutex);
      if (!failure) failure = std::current_exception();
      stop = true;
    }
  };
  if (thread_count <= 1) {
    guarded();
  } else {
    std::vector<std::thread> pool;
    pool.reserve(static_cast<std::size_t>(thread_count));
    for (int t = 0; t < thread_count; ++t) pool.emplace_back(guarded);
    for (std::thread& thread : pool) thread.join();
  }
  if (failure) std::rethrow_exception(failure);
}

}  // namespace brdfmap
