// DataDirLock: one brdfmapd per data directory. An exclusive flock on the directory itself,
// held (the descriptor open) for the lifetime of the object; DATA_DIR/brdfmapd.lock records
// the holder's pid for the refusal message of a second daemon.
#pragma once

#include <string>

namespace brdfmap::service {

class DataDirLock {
 public:
  /// Creates the directory when missing and takes the lock. Throws std::runtime_error naming
  /// the directory (and the holder's pid when the lock file records one) when another process
  /// holds it or the directory cannot be used.
  explicit DataDirLock(const std::string& data_dir);
  ~DataDirLock();
  DataDirLock(const DataDirLock&) = delete;
  DataDirLock& operator=(const DataDirLock&) = delete;

  /// Name of the pid file inside the data directory.
  static constexpr const char* kFileName = "brdfmapd.lock";

 private:
  int fd_ = -1;
};

}  // namespace brdfmap::service
