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
  out << "# HELP brdfmap_queue_depth Fit jobs waiting for a worker.\n"
         "# TYPE brdfmap_queue_depth gauge\n"
      << "brdfmap_queue_depth " << gauges.queue_depth << "\n"
      << "# HELP brdfmap_fits_running Fit jobs running now.\n"
         "# TYPE brdfmap_fits_running gauge\n"
      << "brdfmap_fits_running " << gauges.fits_running << "\n"
      << "# HELP brdfmap_jobs_stored Jobs in the data directory.\n"
         "# TYPE brdfmap_jobs_stored gauge\n"
      << "brdfmap_jobs_stored " << gauges.jobs_stored << "\n"
      << "# HELP brdfmap_render_cache_bytes Bytes held by the render cache.\n"
         "# TYPE brdfmap_render_cache_bytes gauge\n"
      << "brdfmap_render_cache_bytes " << gauges.render_cache_bytes << "\n"
      << "# HELP brdfmap_render_slots_in_use Previews, plots and tables being computed.\n"
         "# TYPE brdfmap_render_slots_in_use gauge\n"
      << "brdfmap_render_slots_in_use " << gauges.render_slots_in_use << "\n"
      << "# HELP brdfmap_render_slots_waiting Requests waiting for a render slot.\n"
         "# TYPE brdfmap_render_slots_waiting gauge\n"
      << "brdfmap_render_slots_waiting " << gauges.render_slots_waiting << "\n"
      << "# HELP brdfmap_renders_shared_total Previews, plots and tables that waited for the same "
         "render of another request instead of rendering again.\n"
         "# TYPE brdfmap_renders_shared_total counter\n"
      << "brdfmap_renders_shared_total " << gauges.renders_shared << "\n"
      << "# HELP brdfmap_exports_shared_total Exports that waited for the same export made for "
         "another request instead of making it again.\n"
         "# TYPE brdfmap_exports_shared_total counter\n"
      << "brdfmap_exports_shared_total " << gauges.exports_shared << "\n"
      << "# HELP brdfmap_exports_waiting Export requests waiting for the same export made for "
         "another request.\n"
         "# TYPE brdfmap_exports_waiting gauge\n"
      << "brdfmap_exports_waiting " << gauges.exports_waiting << "\n"
      << "# HELP brdfmap_upload_slots_in_use Uploads being parsed (POST /v1/fits).\n"
         "# TYPE brdfmap_upload_slots_in_use gauge\n"
      << "brdfmap_upload_slots_in_use " << gauges.upload_slots_in_use << "\n"
      << "# HELP brdfmap_upload_slots_waiting Uploads waiting for a parse slot.\n"
         "# TYPE brdfmap_upload_slots_waiting gauge\n"
      << "brdfmap_upload_slots_waiting " << gauges.upload_slots_waiting << "\n";
  return out.str();
}

}  // namespace brdfmap::service
