#include "daemon/http/metrics.h"

#include <sstream>

namespace brdfmap::service {

void Metrics::count_request(const std::string& route, const std::string& method, int status) {
  std::lock_guard<std::mutex> lock(mutex_);
  ++requests_[{route, method, status}];
}

void Metrics::observe_fit(const std::string& outcome, double seconds) {
  std::lock_guard<std::mutex> lock(mutex_);
  ++fits_[outcome];
  if (outcome == "cancelled" && seconds == 0.0) return;  // never ran: no duration
  ++fit_count_;
  fit_seconds_sum_ += seconds;
  for (std::size_t i = 0; i < kFitBuckets.size(); ++i) {
    if (seconds <= kFitBuckets[i]) ++bucket_counts_[i];
  }
}

std::string Metrics::render(const MetricGauges& gauges) const {
  std::lock_guard<std::mutex> lock(mutex_);
  std::ostringstream out;
  out.precision(9);
  out << "# HELP brdfmap_http_requests_total HTTP requests by route pattern, method and status.\n"
         "# TYPE brdfmap_http_requests_total counter\n";
  for (const auto& [key, count] : requests_) {
    out << "brdfmap_http_requests_total{route=\"" << std::get<0>(key) << "\",method=\""
        << std::get<1>(key) << "\",status=\"" << std::get<2>(key) << "\"} " << count << "\n";
  }
  out << "# HELP brdfmap_fits_total Finished fit jobs by outcome.\n"
         "# TYPE brdfmap_fits_total counter\n";
  for (const char* outcome : {"succeeded", "failed", "cancelled"}) {
    const auto it = fits_.find(outcome);
    out << "brdfmap_fits_total{outcome=\"" << outcome << "\"} "
        << (it == fits_.end() ? 0ull : it->second) << "\n";
  }
  out << "# HELP brdfmap_fit_duration_seconds Wall time of fit runs.\n"
         "# TYPE brdfmap_fit_duration_seconds histogram\n";
  for (std::size_t i = 0; i < kFitBuckets.size(); ++i) {
    out << "brdfmap_fit_duration_seconds_bucket{le=\"" << kFitBuckets[i] << "\"} "
        << bucket_counts_[i] << "\n";
  }
  out << "brdfmap_fit_duration_seconds_bucket{le=\"+Inf\"} " << fit_count_ << "\n"
      << "brdfmap_fit_duration_seconds_sum " << fit_seconds_sum_ << "\n"
      << "brdfmap_fit_duration_seconds_count " << fit_count_ << "\n";
  // The service's gauges and counters: one sample each.
  struct Sample {
    const char* name;
    const char* type;
    const char* help;
    std::size_t value;
  };
  const Sample samples[] = {
      {"brdfmap_queue_depth", "gauge", "Fit jobs waiting for a worker.", gauges.queue_depth},
      {"brdfmap_fits_running", "gauge", "Fit jobs running now.", gauges.fits_running},
      {"brdfmap_jobs_stored", "gauge", "Jobs in the data directory.", gauges.jobs_stored},
      {"brdfmap_render_cache_bytes", "gauge", "Bytes held by the render cache.", gauges.render_cache_bytes},
      {"brdfmap_render_slots_in_use", "gauge", "Previews, plots and tables being computed.",
       gauges.render_slots_in_use},
      {"brdfmap_render_slots_waiting", "gauge", "Requests waiting for a render slot.", gauges.render_slots_waiting},
      {"brdfmap_renders_shared_total", "counter",
       "Previews, plots and tables that waited for the same render of another request instead of rendering again.",
       gauges.renders_shared},
      {"brdfmap_exports_shared_total", "counter",
       "Exports that waited for the same export made for another request instead of making it again.",
       gauges.exports_shared},
      {"brdfmap_exports_waiting", "gauge", "Export requests waiting for the same export made for another request.",
       gauges.exports_waiting},
      {"brdfmap_upload_slots_in_use", "gauge", "Uploads being parsed (POST /v1/fits).", gauges.upload_slots_in_use},
      {"brdfmap_upload_slots_waiting", "gauge", "Uploads waiting for a parse slot.", gauges.upload_slots_waiting},
  };
  for (const Sample& sample : samples) {
    out << "# HELP " << sample.name << " " << sample.help << "\n"
        << "# TYPE " << sample.name << " " << sample.type << "\n"
        << sample.name << " " << sample.value << "\n";
  }
  return out.str();
}

}  // namespace brdfmap::service
