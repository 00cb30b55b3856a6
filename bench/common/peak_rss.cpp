#include "common/peak_rss.h"

#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

namespace brdfmap::bench {

namespace {

double max_rss_mib() {
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  return static_cast<double>(usage.ru_maxrss) / 1024.0;  // ru_maxrss is in KiB on Linux
}

}  // namespace

std::optional<PeakRss> peak_rss_in_child(const std::function<void()>& work) {
  int fds[2];
  if (pipe(fds) != 0) return std::nullopt;
  const pid_t pid = fork();
  if (pid < 0) {
    close(fds[0]);
    close(fds[1]);
    return std::nullopt;
  }
  if (pid == 0) {
    close(fds[0]);
    PeakRss result;
    // The child starts with the parent's resident pages as its own high-water mark.
    result.start_mib = max_rss_mib();
    try {
      work();
    } catch (...) {
      _exit(1);
    }
    result.peak_mib = max_rss_mib();
    const ssize_t written = write(fds[1], &result, sizeof result);
    // _exit: no destructors or atexit handlers of the parent's state run twice.
    _exit(written == static_cast<ssize_t>(sizeof result) ? 0 : 1);
  }
  close(fds[1]);
  PeakRss result;
  const ssize_t got = read(fds[0], &result, sizeof result);
  close(fds[0]);
  int status = 0;
  waitpid(pid, &status, 0);
  if (got != static_cast<ssize_t>(sizeof result) || !WIFEXITED(status) || WEXITSTATUS(status) != 0) {
    return std::nullopt;
  }
  return result;
}

}  // namespace brdfmap::bench
