// run_on_threads (core/math/work_threads.h): every item once, the first exception rethrown.
#include <catch2/catch.hpp>

#include <atomic>
#include <stdexcept>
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
  // Item 10 throws: the caller gets that error, and the workers stop soon after (at their next item).
  std::atomic<int> next{0};
  std::atomic<int> done{0};
  std::atomic<bool> stop{false};
  CHECK_THROWS_WITH(run_on_threads(3, stop,
                                   [&](std::atomic<bool>& stopping) {
                                     for (int i; !stopping.load() && (i = next.fetch_add(1)) < 100000;) {
                                       if (i == 10) throw std::runtime_error("item 10");
                                       ++done;
                                     }
                                   }),
                    "item 10");
  CHECK(stop.load());
  CHECK(done.load() < 100000 - 1);
}
