#include "daemon/jobs/thread_priority.h"

#include <sys/resource.h>
#include <sys/syscall.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>

namespace brdfmap::service {

int lower_thread_priority(int steps) {
  const auto tid = static_cast<id_t>(syscall(SYS_gettid));
  errno = 0;
  const int now = getpriority(PRIO_PROCESS, tid);
  if (errno != 0) return 0;
  if (steps <= 0) return now;
  const int lowered = std::min(19, now + steps);
  return setpriority(PRIO_PROCESS, tid, lowered) == 0 ? lowered : now;
}

}  // namespace brdfmap::service
