// DataDirLock: one brdfmapd per data directory. An exclusive flock on DATA_DIR/brdfmapd.lock,
// held (the descriptor open) for the lifetime of the object; the file records the holder's pid.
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

  /// Name of the lock file inside the data directory.
  static constexpr const char* kFileName = "brdfmapd.lock";

 private:
  int fd_ = -1;
};

}  // namespace brdfmap::service
