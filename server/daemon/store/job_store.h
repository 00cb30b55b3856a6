// JobStore: the embedded, crash-safe storage of fit jobs in the data directory.
//
// Layout (one folder per job):   DATA_DIR/jobs/ID/upload    the body exactly as received
//                                DATA_DIR/jobs/ID/job.json  request, options, status, timings
//                                DATA_DIR/jobs/ID/result.json  fit.json of a finished fit
//                                DATA_DIR/jobs/ID/plot_view  what the plots draw of a large
//                                                            measured table (fit_backend.h)
// Every file is written atomically: write ID/.NAME.tmp, fsync, rename over NAME, fsync the
// folder. A job folder without job.json is an upload that was never acknowledged and is
// removed on load; after a crash (kill -9) every acknowledged job is found again. A deletion
// renames ID to .deleted-ID-RANDOM first (the commit point), then removes the files; load
// removes such tombstones, so a deleted job never comes back.
#pragma once

#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace brdfmap::service {

/// Life cycle of a job: queued -> running -> succeeded | failed | cancelled.
enum class JobStatus { queued, running, succeeded, failed, cancelled };
const char* to_string(JobStatus status);
JobStatus parse_job_status(const std::string& text);  ///< throws std::invalid_argument
inline bool is_finished(JobStatus s) {
  return s == JobStatus::succeeded || s == JobStatus::failed || s == JobStatus::cancelled;
}

/// Everything known about a job except its upload bytes and its result document.
struct JobRecord {
  std::string id;
  JobStatus status = JobStatus::queued;
  std::string source_name;     ///< ?name=, used in error messages
  std::string format;          ///< auto|csv|json|utia|merl|astm as requested
  std::string encoding;        ///< UTIA value encoding as requested
  std::string content_type;    ///< the upload's media type
  std::uint64_t upload_bytes = 0;
  std::map<std::string, std::string> options;  ///< fit options from the query, as given
  std::string idempotency_key;                 ///< empty when none was sent
  std::string request_hash;    ///< hash of body + options, to detect a reused key
  std::string created_at, started_at, finished_at;  ///< RFC 3339 UTC, empty when not yet
  double duration_seconds = 0.0;
  int attempts = 0;            ///< runs started (a restart re-runs an unfinished job)
  std::string error;           ///< why it failed or was cancelled
};

nlohmann::json record_to_json(const JobRecord& record);
JobRecord record_from_json(const nlohmann::json& doc);  ///< throws on missing fields

/// Writes `bytes` to `path` atomically (tmp + fsync + rename + fsync of the folder).
/// Throws std::runtime_error naming the file and the errno text.
void write_file_atomic(const std::string& path, const std::string& bytes);

/// Reads a whole file; std::nullopt when it does not exist. Throws on other errors.
std::optional<std::string> read_file(const std::string& path);

/// The job folders under DATA_DIR/jobs. Not thread-safe by itself: JobManager serialises
/// writes per job.
class JobStore {
 public:
  /// Creates DATA_DIR/jobs when needed; throws std::runtime_error when it cannot.
  explicit JobStore(std::string data_dir);

  /// Stores a new job: the upload first, then job.json (the acknowledgement point). On any
  /// error the folder is removed again and the error rethrown (std::runtime_error for the
  /// file system, nlohmann::json::exception for a record that is not valid UTF-8).
  void create(const JobRecord& record, const std::string& upload);
  /// Replaces job.json; throws (and leaves the old file) when it cannot.
  void save_record(const JobRecord& record);
  void save_result(const std::string& id, const std::string& result_json);
  std::optional<std::string> load_result(const std::string& id) const;
  void save_plot_view(const std::string& id, const std::string& bytes);
  std::optional<std::string> load_plot_view(const std::string& id) const;
  std::string load_upload(const std::string& id) const;
  /// Deletes the job folder and everything in it: renamed to a tombstone first (atomic; the
  /// job is gone for load_all() from then on), then removed. Throws std::runtime_error, with
  /// the job left as it was, when the rename cannot be made durable (read-only, I/O error).
  void remove(const std::string& id);
  /// Every acknowledged job; removes half-written folders; skips (and reports in `problems`)
  /// folders whose job.json cannot be read.
  std::vector<JobRecord> load_all(std::vector<std::string>* problems);
  /// True when a file can be created in the data directory (readiness).
  bool writable() const;

  const std::string& data_dir() const { return data_dir_; }

 private:
  std::string job_dir(const std::string& id) const;
  std::string data_dir_;
  std::string jobs_dir_;
};

/// RFC 3339 UTC timestamp of now, with milliseconds ("2026-01-02T03:04:05.678Z").
std::string now_rfc3339();

/// A new random job id: 16 lowercase hex digits.
std::string new_job_id();

/// FNV-1a 64-bit hash as 16 hex digits (request fingerprints, cache keys; not for security).
std::string fnv1a_hex(const std::string& bytes, std::uint64_t seed = 1469598103934665603ull);

}  // namespace brdfmap::service
