// Whole-process timing for the start-up bench: a command started with posix_spawn, its output
// captured, its wall time from a monotonic clock around spawn and reap, and its CPU time (user
// + system) from the kernel's accounting of the reaped child (wait4). Nothing goes through a
// shell.
#pragma once

#include <sys/types.h>

#include <string>
#include <vector>

namespace brdfmap::bench {

/// One finished run.
struct ProcessRun {
  int exit_code = -1;      ///< -1 when it did not exit normally (or could not start)
  double wall_seconds = 0.0;
  double cpu_seconds = 0.0;
  std::string output;      ///< standard output and standard error, in order
};

/// Runs `argv` (argv[0] the executable's path) to its end.
ProcessRun run_process(const std::vector<std::string>& argv);

/// A child left running (the daemon): its pid and the first line matching `ready_text` of its
/// standard output, read for at most `timeout_seconds` (empty line when it never came).
struct StartedProcess {
  pid_t pid = -1;
  int output_fd = -1;  ///< kept open until stop_process (a closed pipe would end a child that writes)
  std::string ready_line;
  double seconds_to_ready = 0.0;
};

/// Starts `argv` and waits for a line of its standard output containing `ready_text`.
StartedProcess start_process(const std::vector<std::string>& argv, const std::string& ready_text,
                             double timeout_seconds);

/// SIGTERM, then waits for it.
void stop_process(StartedProcess& process);

/// True when a mapped file of process `pid` has `name` in its path (/proc/PID/maps).
bool process_maps_library(pid_t pid, const std::string& name);

}  // namespace brdfmap::bench
