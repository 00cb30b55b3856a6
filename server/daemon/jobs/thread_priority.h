// lower_thread_priority: the calling thread's nice value raised by a number of steps, counted
// from the value it has now (the process's when the thread has not changed it), at most 19.
//
// Why relative: the render threads (--render-nice), the upload lane and the fit workers must
// stay below the connection threads whatever nice value the daemon was started with. An
// absolute value did not: under `nice -n 10` an unprivileged daemon could not set 5 (the call
// is refused) and kept its renders and fits at the connection threads' priority, and a
// privileged one set them to 5, above its connection threads.
#pragma once

namespace brdfmap::service {

/// Linux: the nice value is per thread. Returns the nice value the thread has afterwards (its
/// old one when the system refused).
int lower_thread_priority(int steps);

}  // namespace brdfmap::service
