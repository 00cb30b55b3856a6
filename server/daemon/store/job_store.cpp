#include "daemon/store/job_store.h"

#include <dirent.h>
#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <ctime>
#include <mutex>
#include <random>
#include <stdexcept>

namespace brdfmap::service {
namespace {

std::runtime_error os_error(const std::string& what, const std::string& path) {
  return std::runtime_error(what + " '" + path + "': " + std::strerror(errno));
}

void make_dir(const std::string& path) {
  if (::mkdir(path.c_str(), 0750) != 0 && errno != EEXIST) throw os_error("cannot create", path);
}

/// mkdir -p: the data directory may be a fresh relative path such as ./var.
void make_dirs(const std::string& path) {
  for (std::size_t pos = 1; pos <= path.size(); ++pos) {
    if (pos == path.size() || path[pos] == '/') make_dir(path.substr(0, pos));
  }
}

void fsync_path(const std::string& path, int flags) {
  const int fd = ::open(path.c_str(), flags | O_CLOEXEC);
  if (fd < 0) throw os_error("cannot open", path);
  const int rc = ::fsync(fd);
  ::close(fd);
  if (rc != 0) throw os_error("cannot fsync", path);
}

std::string parent_of(const std::string& path) {
  const auto slash = path.rfind('/');
  return slash == std::string::npos ? "." : (slash == 0 ? "/" : path.substr(0, slash));
}

/// Name prefix of a job folder being deleted: DATA_DIR/jobs/.deleted-ID-RANDOM.
constexpr const char* kTombstonePrefix = ".deleted-";

bool is_job_id(const std::string& name) {
  if (name.size() != 16) return false;
  for (char ch : name) {
    if (!((ch >= '0' && ch <= '9') || (ch >= 'a' && ch <= 'f'))) return false;
  }
  return true;
}

void remove_tree(const std::string& path) {
  if (DIR* dir = ::opendir(path.c_str())) {
    while (const dirent* entry = ::readdir(dir)) {
      const std::string name = entry->d_name;
      if (name == "." || name == "..") continue;
      // Job folders hold only plain files; anything else is left for the operator.
      ::unlink((path + "/" + name).c_str());
    }
    ::closedir(dir);
  }
  if (::rmdir(path.c_str()) != 0 && errno != ENOENT) throw os_error("cannot remove", path);
}

}  // namespace

const char* to_string(JobStatus status) {
  switch (status) {
    case JobStatus::queued: return "queued";
    case JobStatus::running: return "running";
    case JobStatus::succeeded: return "succeeded";
    case JobStatus::failed: return "failed";
    case JobStatus::cancelled: return "cancelled";
  }
  return "failed";
}

JobStatus parse_job_status(const std::string& text) {
  for (JobStatus s : {JobStatus::queued, JobStatus::running, JobStatus::succeeded,
                      JobStatus::failed, JobStatus::cancelled}) {
    if (text == to_string(s)) return s;
  }
  throw std::invalid_argument("status must be queued|running|succeeded|failed|cancelled, got '" +
                              text + "'");
}

nlohmann::json record_to_json(const JobRecord& r) {
  return {{"id", r.id},
          {"status", to_string(r.status)},
          {"source_name", r.source_name},
          {"format", r.format},
          {"encoding", r.encoding},
          {"content_type", r.content_type},
          {"upload_bytes", r.upload_bytes},
          {"options", r.options},
          {"idempotency_key", r.idempotency_key},
          {"request_hash", r.request_hash},
          {"created_at", r.created_at},
          {"started_at", r.started_at},
          {"finished_at", r.finished_at},
          {"duration_seconds", r.duration_seconds},
          {"attempts", r.attempts},
          {"error", r.error}};
}

JobRecord record_from_json(const nlohmann::json& doc) {
  JobRecord r;
  r.id = doc.at("id").get<std::string>();
  r.status = parse_job_status(doc.at("status").get<std::string>());
  r.source_name = doc.at("source_name").get<std::string>();
  r.format = doc.at("format").get<std::string>();
  r.encoding = doc.at("encoding").get<std::string>();
  r.content_type = doc.at("content_type").get<std::string>();
  r.upload_bytes = doc.at("upload_bytes").get<std::uint64_t>();
  r.options = doc.at("options").get<std::map<std::string, std::string>>();
  r.idempotency_key = doc.at("idempotency_key").get<std::string>();
  r.request_hash = doc.at("request_hash").get<std::string>();
  r.created_at = doc.at("created_at").get<std::string>();
  r.started_at = doc.at("started_at").get<std::string>();
  r.finished_at = doc.at("finished_at").get<std::string>();
  r.duration_seconds = doc.at("duration_seconds").get<double>();
  r.attempts = doc.at("attempts").get<int>();
  r.error = doc.at("error").get<std::string>();
  return r;
}

void write_file_atomic(const std::string& path, const std::string& bytes) {
  const std::string dir = parent_of(path);
  const std::string tmp = dir + "/." + path.substr(dir.size() + 1) + ".tmp";
  const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0640);
  if (fd < 0) throw os_error("cannot create", tmp);
  std::size_t done = 0;
  while (done < bytes.size()) {
    const ssize_t n = ::write(fd, bytes.data() + done, bytes.size() - done);
    if (n < 0) {
      if (errno == EINTR) continue;
      const auto error = os_error("cannot write", tmp);
      ::close(fd);
      throw error;
    }
    done += static_cast<std::size_t>(n);
  }
  // Why fsync before rename: otherwise a crash can leave the new name pointing at an empty or
  // partial file on file systems that reorder metadata and data writes.
  if (::fsync(fd) != 0) {
    const auto error = os_error("cannot fsync", tmp);
    ::close(fd);
    throw error;
  }
  ::close(fd);
  if (::rename(tmp.c_str(), path.c_str()) != 0) throw os_error("cannot rename to", path);
  // Why fsync the folder: the rename itself is only durable once the directory is.
  fsync_path(dir, O_RDONLY | O_DIRECTORY);
}

std::optional<std::string> read_file(const std::string& path) {
  std::FILE* file = std::fopen(path.c_str(), "rb");
  if (!file) {
    if (errno == ENOENT) return std::nullopt;
    throw os_error("cannot open", path);
  }
  std::string bytes;
  char buffer[1 << 16];
  std::size_t n = 0;
  while ((n = std::fread(buffer, 1, sizeof buffer, file)) > 0) bytes.append(buffer, n);
  const bool failed = std::ferror(file) != 0;
  std::fclose(file);
  if (failed) throw std::runtime_error("cannot read '" + path + "'");
  return bytes;
}

JobStore::JobStore(std::string data_dir) : data_dir_(std::move(data_dir)) {
  while (data_dir_.size() > 1 && data_dir_.back() == '/') data_dir_.pop_back();
  jobs_dir_ = data_dir_ + "/jobs";
  make_dirs(jobs_dir_);
}

std::string JobStore::job_dir(const std::string& id) const { return jobs_dir_ + "/" + id; }

void JobStore::create(const JobRecord& record, const std::string& upload) {
  // Serialised before anything is written: a record that cannot be written as JSON (text that
  // is not UTF-8) throws here and leaves no folder behind.
  const std::string record_text = record_to_json(record).dump(2) + "\n";
  const std::string dir = job_dir(record.id);
  if (::mkdir(dir.c_str(), 0750) != 0) throw os_error("cannot create", dir);
  try {
    fsync_path(jobs_dir_, O_RDONLY | O_DIRECTORY);
    write_file_atomic(dir + "/upload", upload);
    write_file_atomic(dir + "/job.json", record_text);  // the acknowledgement point
  } catch (...) {
    // Never an upload without its job.json: nothing was acknowledged, the folder goes.
    try {
      remove_tree(dir);
    } catch (const std::exception&) {
      // Left for load_all(), which removes folders without job.json at the next start.
    }
    throw;
  }
}

void JobStore::save_record(const JobRecord& record) {
  const std::string text = record_to_json(record).dump(2) + "\n";
  write_file_atomic(job_dir(record.id) + "/job.json", text);
}

void JobStore::save_result(const std::string& id, const std::string& result_json) {
  write_file_atomic(job_dir(id) + "/result.json", result_json);
}

std::optional<std::string> JobStore::load_result(const std::string& id) const {
  return read_file(job_dir(id) + "/result.json");
}

void JobStore::save_plot_view(const std::string& id, const std::string& bytes) {
  write_file_atomic(job_dir(id) + "/plot_view", bytes);
}

std::optional<std::string> JobStore::load_plot_view(const std::string& id) const {
  return read_file(job_dir(id) + "/plot_view");
}

std::string JobStore::load_upload(const std::string& id) const {
  auto bytes = read_file(job_dir(id) + "/upload");
  if (!bytes) throw std::runtime_error("job " + id + ": the stored upload is missing");
  return std::move(*bytes);
}

void JobStore::remove(const std::string& id) {
  // Atomic from the API's view: the rename to a tombstone name is the deletion (load_all never
  // loads a tombstone, it removes it); the files go afterwards, and a crash in between only
  // leaves a tombstone for the next start.
  const std::string dir = job_dir(id);
  const std::string tombstone = jobs_dir_ + "/" + kTombstonePrefix + id + "-" + new_job_id();
  if (::rename(dir.c_str(), tombstone.c_str()) != 0) throw os_error("cannot remove", dir);
  try {
    fsync_path(jobs_dir_, O_RDONLY | O_DIRECTORY);
  } catch (const std::exception&) {
    // Not durable: undo, so the job stays as it was (the caller answers that it failed).
    const int saved = errno;
    if (::rename(tombstone.c_str(), dir.c_str()) == 0) {
      errno = saved;
      throw os_error("cannot remove", dir);
    }
    // The tombstone stays and the job is gone either way: a restart will not load it.
  }
  try {
    remove_tree(tombstone);
  } catch (const std::exception&) {
    // A tombstone that cannot be removed now is removed by load_all() at the next start.
  }
}

std::vector<JobRecord> JobStore::load_all(std::vector<std::string>* problems) {
  std::vector<JobRecord> records;
  DIR* dir = ::opendir(jobs_dir_.c_str());
  if (!dir) throw os_error("cannot list", jobs_dir_);
  std::vector<std::string> names;
  while (const dirent* entry = ::readdir(dir)) names.emplace_back(entry->d_name);
  ::closedir(dir);
  for (const auto& name : names) {
    if (name.compare(0, std::strlen(kTombstonePrefix), kTombstonePrefix) == 0) {
      // A deleted job whose files were not all removed (a crash, a read-only moment).
      try {
        remove_tree(jobs_dir_ + "/" + name);
      } catch (const std::exception& e) {
        if (problems) problems->push_back(e.what());
      }
      continue;
    }
    if (!is_job_id(name)) continue;
    const std::string path = job_dir(name) + "/job.json";
    std::optional<std::string> text;
    try {
      text = read_file(path);
    } catch (const std::exception& e) {
      if (problems) problems->push_back(e.what());
      continue;
    }
    if (!text) {
      // Never acknowledged (the process died between the upload and job.json): drop it.
      remove_tree(job_dir(name));
      continue;
    }
    try {
      JobRecord record = record_from_json(nlohmann::json::parse(*text));
      if (record.id != name) throw std::runtime_error("id does not match its folder");
      records.push_back(std::move(record));
    } catch (const std::exception& e) {
      if (problems) problems->push_back(path + ": " + e.what());
    }
  }
  return records;
}

bool JobStore::writable() const {
  return ::access(jobs_dir_.c_str(), W_OK | X_OK) == 0;
}

std::string now_rfc3339() {
  const auto now = std::chrono::system_clock::now();
  const std::time_t seconds = std::chrono::system_clock::to_time_t(now);
  const auto millis =
      std::chrono::duration_cast<std::chrono::milliseconds>(now.time_since_epoch()).count() % 1000;
  std::tm utc{};
  ::gmtime_r(&seconds, &utc);
  char text[96];
  std::snprintf(text, sizeof text, "%04d-%02d-%02dT%02d:%02d:%02d.%03dZ", utc.tm_year + 1900,
                utc.tm_mon + 1, utc.tm_mday, utc.tm_hour, utc.tm_min, utc.tm_sec,
                static_cast<int>(millis));
  return text;
}

std::string new_job_id() {
  static std::mutex mutex;
  static std::mt19937_64 engine([] {
    std::random_device device;
    return (static_cast<std::uint64_t>(device()) << 32) ^ device() ^
           static_cast<std::uint64_t>(
               std::chrono::steady_clock::now().time_since_epoch().count());
  }());
  std::lock_guard<std::mutex> lock(mutex);
  char text[17];
  std::snprintf(text, sizeof text, "%016llx", static_cast<unsigned long long>(engine()));
  return text;
}

std::string fnv1a_hex(const std::string& bytes, std::uint64_t seed) {
  std::uint64_t hash = seed;
  for (unsigned char ch : bytes) {
    hash ^= ch;
    hash *= 1099511628211ull;
  }
  char text[17];
  std::snprintf(text, sizeof text, "%016llx", static_cast<unsigned long long>(hash));
  return text;
}

}  // namespace brdfmap::service
