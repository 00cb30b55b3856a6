// run_on_threads (core/math/work_threads.h): every item once, the first exception rethrown.
#include <catch2/catch.hpp>

#include <atomic>
#include <chrono>
#include <stdexcept>
#include <thread>
#include <vector>

#include "math/work_threads.h"

using namespace brdfmap;

TEST_CASE("run_on_threads: every item once on any thread count, the first failure rethrown and the others stopped",
          "[math]") {
  for (const int threads : {0, 1, 2, 5}) {
    CAPTURE(threads);
    std::vector<std::atomic<int>> taken(1000);
    std::atomic<int> next{0};
    std::atomic<bool> stop{false};
    run_on_threads(threads, stop, [&](std::atomic<bool>& stopping) {
      for (int i; !stopping.load() && (i = next.fetch_add(1)) < 1000;) ++taken[static_cast<std::size_t>(i)];
    });
    for (const auto& t : taken) REQUIRE(t.load() == 1);
    CHECK_FALSE(stop.load());
  }
  // The first worker to start throws; the others wait until they see `stop`, which only
  // run_on_threads sets here (after catching that error): each counts that it was stopped. A
  // bounded wait, so that a missing stop fails the count instead of hanging the test.
  std::atomic<int> started{0};
  std::atomic<int> stopped_by_flag{0};
  std::atomic<bool> stop{false};
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(20);
  CHECK_THROWS_WITH(run_on_threads(3, stop,
                                   [&](std::atomic<bool>& stopping) {
                                     if (started.fetch_add(1) == 0) throw std::runtime_error("the first worker");
                                     while (!stopping.load()) {
                                       if (std::chrono::steady_clock::now() > deadline) return;
                                       std::this_thread::yield();
                                     }
                                     ++stopped_by_flag;
                                   }),
                    "the first worker");
  CHECK(stop.load());
  CHECK(started.load() == 3);
  CHECK(stopped_by_flag.load() == 2);
}
