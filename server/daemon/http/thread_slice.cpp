#include "daemon/http/thread_slice.h"

#include <sys/resource.h>
#include <sys/syscall.h>
#include <unistd.h>

#include <cerrno>
#include <cstdint>
#include <cstring>

namespace brdfmap::service {
namespace {

// struct sched_attr of sched_setattr(2) (the C library has no wrapper, glibc 2.36).
struct SchedAttr {
  std::uint32_t size;
  std::uint32_t sched_policy;
  std::uint64_t sched_flags;
  std::int32_t sched_nice;
  std::uint32_t sched_priority;
  std::uint64_t sched_runtime;
  std::uint64_t sched_deadline;
  std::uint64_t sched_period;
};

constexpr std::uint32_t kSchedOther = 0;

}  // namespace

bool request_time_slice(std::chrono::nanoseconds slice) {
#if defined(SYS_sched_setattr)
  SchedAttr attr;
  std::memset(&attr, 0, sizeof attr);
  attr.size = sizeof attr;
  attr.sched_policy = kSchedOther;
  // Why the current nice value: sched_setattr sets it too, and 0 would undo a thread's lowered
  // priority (or be refused for one raised by the administrator).
  errno = 0;
  const int nice = getpriority(PRIO_PROCESS, static_cast<id_t>(syscall(SYS_gettid)));
  attr.sched_nice = errno == 0 ? nice : 0;
  attr.sched_runtime = static_cast<std::uint64_t>(slice.count());
  return syscall(SYS_sched_setattr, 0, &attr, 0) == 0;
#else
  (void)slice;
  return false;
#endif
}

namespace {
thread_local bool t_bulk = false;
}  // namespace

void begin_bulk_request() {
  if (t_bulk) return;
  const auto slice = current_time_slice();
  // Only a thread that has the connection threads' slice (the kernel took it) changes it.
  if (!slice || *slice != std::chrono::nanoseconds(kConnectionThreadSlice)) return;
  t_bulk = request_time_slice(kBulkRequestSlice);
}

void end_bulk_request() {
  if (!t_bulk) return;
  t_bulk = false;
  (void)request_time_slice(kConnectionThreadSlice);
}

std::optional<std::chrono::nanoseconds> current_time_slice() {
#if defined(SYS_sched_getattr)
  SchedAttr attr;
  std::memset(&attr, 0, sizeof attr);
  if (syscall(SYS_sched_getattr, 0, &attr, sizeof attr, 0) != 0) return std::nullopt;
  return std::chrono::nanoseconds(attr.sched_runtime);
#else
  return std::nullopt;
#endif
}

}  // namespace brdfmap::service
