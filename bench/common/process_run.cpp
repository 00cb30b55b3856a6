#include "common/process_run.h"

#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <fstream>

#include "common/bench_support.h"

extern char** environ;

namespace brdfmap::bench {

namespace {

std::vector<char*> c_arguments(std::vector<std::string>& argv) {
  std::vector<char*> pointers;
  for (std::string& a : argv) pointers.push_back(a.data());
  pointers.push_back(nullptr);
  return pointers;
}

/// Spawns `argv` with stdout and stderr on the write end of a new pipe; returns the read end.
int spawn_with_pipe(std::vector<std::string> argv, pid_t& pid) {
  int fds[2];
  if (pipe(fds) != 0) return -1;
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_adddup2(&actions, fds[1], STDOUT_FILENO);
  posix_spawn_file_actions_adddup2(&actions, fds[1], STDERR_FILENO);
  posix_spawn_file_actions_addclose(&actions, fds[0]);
  posix_spawn_file_actions_addopen(&actions, STDIN_FILENO, "/dev/null", O_RDONLY, 0);
  std::vector<char*> pointers = c_arguments(argv);
  const int rc = posix_spawn(&pid, pointers[0], &actions, nullptr, pointers.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  close(fds[1]);
  if (rc != 0) {
    close(fds[0]);
    pid = -1;
    return -1;
  }
  return fds[0];
}

}  // namespace

ProcessRun run_process(const std::vector<std::string>& argv) {
  ProcessRun run;
  const double start = now_seconds();
  pid_t pid = -1;
  const int out = spawn_with_pipe(argv, pid);
  if (out < 0) {
    run.output = "cannot start " + argv.at(0);
    return run;
  }
  char buffer[4096];
  for (ssize_t n; (n = read(out, buffer, sizeof buffer)) != 0;) {
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) break;
    run.output.append(buffer, static_cast<std::size_t>(n));
  }
  close(out);
  int status = 0;
  struct rusage usage {};
  while (wait4(pid, &status, 0, &usage) < 0 && errno == EINTR) {
  }
  run.wall_seconds = now_seconds() - start;
  run.cpu_seconds = usage.ru_utime.tv_sec + usage.ru_stime.tv_sec +
                    1e-6 * (usage.ru_utime.tv_usec + usage.ru_stime.tv_usec);
  run.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return run;
}

StartedProcess start_process(const std::vector<std::string>& argv, const std::string& ready_text,
                             double timeout_seconds) {
  StartedProcess process;
  const double start = now_seconds();
  const int out = spawn_with_pipe(argv, process.pid);
  if (out < 0) return process;
  std::string text;
  char buffer[256];
  while (now_seconds() - start < timeout_seconds) {
    const ssize_t n = read(out, buffer, sizeof buffer);
    if (n <= 0) break;
    text.append(buffer, static_cast<std::size_t>(n));
    const std::size_t at = text.find(ready_text);
    const std::size_t end = at == std::string::npos ? at : text.find('\n', at);
    if (end != std::string::npos) {
      const std::size_t begin = text.rfind('\n', at);
      process.ready_line = text.substr(begin == std::string::npos ? 0 : begin + 1,
                                       end - (begin == std::string::npos ? 0 : begin + 1));
      process.seconds_to_ready = now_seconds() - start;
      break;
    }
  }
  // Kept open: the child's later output (the daemon logs at level warn: a few lines at most)
  // stays in the pipe's buffer instead of failing on a closed pipe.
  process.output_fd = out;
  return process;
}

void stop_process(StartedProcess& process) {
  if (process.pid <= 0) {
    if (process.output_fd >= 0) close(process.output_fd);
    process.output_fd = -1;
    return;
  }
  kill(process.pid, SIGTERM);
  int status = 0;
  waitpid(process.pid, &status, 0);
  process.pid = -1;
  if (process.output_fd >= 0) close(process.output_fd);
  process.output_fd = -1;
}

bool process_maps_library(pid_t pid, const std::string& name) {
  std::ifstream maps("/proc/" + std::to_string(pid) + "/maps");
  std::string line;
  while (std::getline(maps, line)) {
    if (line.find(name) != std::string::npos) return true;
  }
  return false;
}

}  // namespace brdfmap::bench
