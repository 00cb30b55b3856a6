#include "daemon/jobs/finished_jobs.h"

namespace brdfmap::service {

std::size_t FinishedJobs::bytes_of(const JobWithResult& job) {
  const JobRecord& r = job.job.record;
  std::size_t bytes = sizeof(Entry) + r.id.size() + r.source_name.size() + r.error.size() +
                      r.request_hash.size() + r.idempotency_key.size() + 256;
  for (const auto& [key, value] : r.options) bytes += key.size() + value.size() + 64;
  if (job.result_json) bytes += job.result_json->size();
  return bytes;
}

std::shared_ptr<const JobWithResult> FinishedJobs::find(const std::string& id) {
  std::lock_guard<std::mutex> lock(mutex_);
  const auto it = jobs_.find(id);
  if (it == jobs_.end()) return nullptr;
  order_.splice(order_.begin(), order_, it->second.place);
  return it->second.job;
}

void FinishedJobs::remember(const JobWithResult& job) {
  if (!is_finished(job.job.record.status) || max_jobs_ == 0) return;
  const std::size_t bytes = bytes_of(job);
  if (bytes > max_bytes_) return;
  const std::string& id = job.job.record.id;
  // The progress of a finished job is never shown; a snapshot keeps none. Copied before the
  // lock is taken.
  auto kept = std::make_shared<const JobWithResult>(
      JobWithResult{JobSnapshot{job.job.record, std::nullopt}, job.result_json});
  std::lock_guard<std::mutex> lock(mutex_);
  if (const auto it = jobs_.find(id); it != jobs_.end()) erase(it);
  while (!order_.empty() && (jobs_.size() >= max_jobs_ || bytes_ + bytes > max_bytes_)) {
    erase(jobs_.find(order_.back()));
  }
  order_.push_front(id);
  jobs_.emplace(id, Entry{std::move(kept), bytes, order_.begin()});
  bytes_ += bytes;
}

void FinishedJobs::forget(const std::string& id) {
  std::lock_guard<std::mutex> lock(mutex_);
  if (const auto it = jobs_.find(id); it != jobs_.end()) erase(it);
}

std::size_t FinishedJobs::size() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return jobs_.size();
}

void FinishedJobs::erase(std::unordered_map<std::string, Entry>::iterator it) {
  bytes_ -= it->second.bytes;
  order_.erase(it->second.place);
  jobs_.erase(it);
}

}  // namespace brdfmap::service
