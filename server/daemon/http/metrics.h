// Metrics: the counters behind GET /metrics, rendered in the Prometheus text format 0.0.4.
#pragma once

#include <array>
#include <cstddef>
#include <map>
#include <mutex>
#include <string>
#include <tuple>

namespace brdfmap::service {

/// Gauges sampled at scrape time.
struct MetricGauges {
  std::size_t queue_depth = 0;
  std::size_t fits_running = 0;
  std::size_t render_cache_bytes = 0;
  std::size_t jobs_stored = 0;
  std::size_t render_slots_in_use = 0;
  std::size_t render_slots_waiting = 0;
  std::size_t renders_shared = 0;  ///< a counter: answers made of another request's render
  std::size_t exports_shared = 0;  ///< a counter: exports answered with another request's
  std::size_t exports_waiting = 0;  ///< export requests waiting for another request's export
  std::size_t upload_slots_in_use = 0;  ///< upload parses running (the upload lane's slots)
  std::size_t upload_slots_waiting = 0;  ///< uploads waiting for a parse slot
};

/// Thread-safe counters: requests by route/method/status, fits by outcome, fit durations.
class Metrics {
 public:
  /// `route` is the route pattern ("/v1/fits/{id}"), never the raw path (bounded label set).
  void count_request(const std::string& route, const std::string& method, int status);
  void observe_fit(const std::string& outcome, double seconds);
  std::string render(const MetricGauges& gauges) const;

  /// Upper bounds (seconds) of the fit duration histogram buckets.
  static constexpr std::array<double, 10> kFitBuckets = {0.1, 0.25, 0.5, 1,  2.5,
                                                         5,   10,   30,  60, 300};

 private:
  mutable std::mutex mutex_;
  std::map<std::tuple<std::string, std::string, int>, unsigned long long> requests_;
  std::map<std::string, unsigned long long> fits_;
  std::array<unsigned long long, kFitBuckets.size()> bucket_counts_{};
  unsigned long long fit_count_ = 0;
  double fit_seconds_sum_ = 0.0;
};

}  // namespace brdfmap::service
