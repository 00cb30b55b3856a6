#include "daemon/store/data_dir_lock.h"

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <stdexcept>

namespace brdfmap::service {

DataDirLock::DataDirLock(const std::string& data_dir) {
  std::error_code ec;
  std::filesystem::create_directories(data_dir, ec);
  if (ec) throw std::runtime_error("cannot create data directory " + data_dir + ": " + ec.message());
  const std::string path = (std::filesystem::path(data_dir) / kFileName).string();
  // Why lock the directory itself: that works on a read-only data directory too (the
  // daemon still serves the stored jobs there); the lock file only records the pid.
  fd_ = ::open(data_dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (fd_ < 0) {
    throw std::runtime_error("cannot open data directory " + data_dir + ": " + std::strerror(errno));
  }
  if (::flock(fd_, LOCK_EX | LOCK_NB) != 0) {
    const int err = errno;
    ::close(fd_);
    fd_ = -1;
    if (err != EWOULDBLOCK) {
      throw std::runtime_error("cannot lock data directory " + data_dir + ": " + std::strerror(err));
    }
    std::string holder;
    const int pid_fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
    if (pid_fd >= 0) {
      char buffer[32] = {};
      const ssize_t n = ::read(pid_fd, buffer, sizeof buffer - 1);
      ::close(pid_fd);
      std::string text(buffer, n > 0 ? static_cast<std::size_t>(n) : 0);
      while (!text.empty() && (text.back() == '\n' || text.back() == ' ')) text.pop_back();
      if (!text.empty() && text.find_first_not_of("0123456789") == std::string::npos) {
        holder = " (pid " + text + ")";
      }
    }
    throw std::runtime_error("data directory " + data_dir + " is in use by another brdfmapd" +
                             holder + "; one daemon per data directory");
  }
  // Best effort (a read-only directory keeps no pid): the refusal of a second daemon names it.
  const int pid_fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (pid_fd >= 0) {
    const std::string pid = std::to_string(::getpid()) + "\n";
    if (::write(pid_fd, pid.data(), pid.size()) < 0) {
      // The lock holds all the same; only the pid hint is missing.
    }
    ::close(pid_fd);
  }
}

DataDirLock::~DataDirLock() {
  if (fd_ >= 0) ::close(fd_);
}

}  // namespace brdfmap::service
