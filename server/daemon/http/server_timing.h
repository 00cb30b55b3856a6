// ServerTiming: where a request's time went inside the daemon, sent back as a `Server-Timing`
// response header (W3C Server Timing) on every answer of a route handler:
//
//     Server-Timing: app;dur=0.734, db;dur=0.512
//
// `app` is the handler's wall time in milliseconds, from the route's start to the response
// being ready (a body streamed afterwards is not included); `db` is the part of it the
// connection thread spent waiting for the job database (--store postgres: the wait for a free
// connection of the requests' pool and the statements themselves), absent when the request
// did not use it. A client's latency minus `app` is the time spent outside the handler: in the
// kernel's queues, waiting for a CPU, reading the request and writing the answer.
//
// The database time is counted per connection thread (thread_local): the job queue adds to it
// from whatever route calls it, without a parameter through every layer. Work handed to other
// threads (renders) is not counted.
#pragma once

#include <chrono>
#include <string>

namespace brdfmap::service::server_timing {

/// Starts counting for the request the calling thread is about to handle.
void begin();
/// Adds `waited` to the calling thread's database time.
void add_database(std::chrono::steady_clock::duration waited);
/// The header value for the current request, `handler` its wall time so far.
std::string header_value(std::chrono::steady_clock::duration handler);

}  // namespace brdfmap::service::server_timing
