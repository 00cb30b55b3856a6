// FinishedJobs: the last finished jobs a replica read (record and result document), so that a
// status read of one asks the database only whether the job still exists.
//
// Why this is safe to keep: once a job is finished (succeeded, failed, cancelled) no statement
// of the job store changes its row or its result again (claim, renewal, release, complete and
// cancel all require a queued or running job); the only change left is its deletion, which a
// replica may answer for another one, so a kept job is never answered without asking the
// database that it still exists (PostgresJobStore::exists). Job ids are never reused.
//
// Bounded by count and by the bytes of the documents kept; the least recently used go first.
#pragma once

#include <cstddef>
#include <list>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <unordered_map>

#include "daemon/jobs/job_queue.h"

namespace brdfmap::service {

class FinishedJobs {
 public:
  FinishedJobs(std::size_t max_jobs, std::size_t max_bytes)
      : max_jobs_(max_jobs), max_bytes_(max_bytes) {}

  /// The kept job (most recently used now); null when it is not kept. Shared, so that the
  /// lock is held for a lookup only, not for a copy of the document.
  std::shared_ptr<const JobWithResult> find(const std::string& id);
  /// Keeps `job` when it is finished and small enough; anything else is ignored.
  void remember(const JobWithResult& job);
  void forget(const std::string& id);
  std::size_t size() const;

 private:
  struct Entry {
    std::shared_ptr<const JobWithResult> job;
    std::size_t bytes = 0;
    std::list<std::string>::iterator place;  ///< in order_
  };
  static std::size_t bytes_of(const JobWithResult& job);
  void erase(std::unordered_map<std::string, Entry>::iterator it);

  const std::size_t max_jobs_, max_bytes_;
  mutable std::mutex mutex_;
  std::unordered_map<std::string, Entry> jobs_;
  std::list<std::string> order_;  ///< most recently used first
  std::size_t bytes_ = 0;
};

}  // namespace brdfmap::service
