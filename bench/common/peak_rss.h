// Peak resident memory of one piece of work, measured in a child process of its own so that
// neither earlier measurements nor the allocator's retained pages of the bench inflate it.
#pragma once

#include <functional>
#include <optional>

namespace brdfmap::bench {

/// Resident set of a forked child: when it started (the pages it shares with the bench) and
/// its peak after running the work; the work's own cost is peak - start.
struct PeakRss {
  double start_mib = 0.0;
  double peak_mib = 0.0;
  double increase_mib() const { return peak_mib - start_mib; }
};

/// Runs `work` once in a forked child and returns its getrusage(RUSAGE_SELF).ru_maxrss before
/// and after; std::nullopt when fork fails or the child does not report (the work threw).
std::optional<PeakRss> peak_rss_in_child(const std::function<void()>& work);

}  // namespace brdfmap::bench
