// Time slices of the connection threads. Linux's fair scheduler (EEVDF, 6.12 and later) lets a
// thread ask for a shorter slice than the default (sched_setattr, `sched_runtime` of a
// SCHED_OTHER thread; no privilege needed): its virtual deadline comes sooner, so when it wakes
// (a request arrived, the database answered) it preempts a thread that is running a longer
// slice at the same or a lower priority instead of waiting for that slice to end. The
// connection threads run a request for well under a millisecond of CPU and then sleep; renders,
// fits, other processes and the database's backends run long. Under the 64-client mix on two
// cores the time a status read waited outside its handler was most of its latency
// (bench_service's Server-Timing split).
#pragma once

#include <chrono>
#include <optional>

namespace brdfmap::service {

/// The slice the connection threads ask for.
inline constexpr std::chrono::microseconds kConnectionThreadSlice{300};

/// The slice a connection thread runs a bulk request on: everything but the status reads,
/// lists and probes (uploads, deletions, evaluations, previews, plots, tables, exports). Why:
/// the 64-client mix's status reads that wait longest arrive in bursts with bulk requests on
/// the other connections, all woken at once; among threads woken together the scheduler runs
/// the earliest virtual deadline first, which the shorter slice gives, so the status reads and
/// lists are answered before the bulk requests' CPU instead of after a fair share of it.
/// Longer than the kernel's default (0.75 ms x (1 + log2 cores)), so that the database's
/// backends, which answer the status reads, come first too.
inline constexpr std::chrono::microseconds kBulkRequestSlice{4000};

/// The calling connection thread runs on kBulkRequestSlice until end_bulk_request() (no
/// effect when it does already, or when the kernel refused the connection threads' slice).
void begin_bulk_request();
/// Back to kConnectionThreadSlice when begin_bulk_request() changed it: after a bulk
/// request's answer was sent, and when its connection ends.
void end_bulk_request();

/// Asks for `slice` for the calling thread (its policy, SCHED_OTHER, and nice value kept).
/// False when the kernel refuses; a kernel without custom slices accepts and ignores it.
bool request_time_slice(std::chrono::nanoseconds slice);

/// The calling thread's slice as the kernel reports it (sched_getattr), std::nullopt when it
/// cannot be read.
std::optional<std::chrono::nanoseconds> current_time_slice();

}  // namespace brdfmap::service
