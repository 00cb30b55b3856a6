// Test harness of the service tests: the real brdfmapd as a child process on an ephemeral
// loopback port, the target the HTTP suite talks to (a shared child, or an external server
// named by BRDFMAP_TEST_URL such as the container), synthetic tables, and a checker of JSON
// bodies against the schemas of api/openapi.yaml.
#pragma once

#include <sys/types.h>

#include <chrono>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include <httplib.h>

#include <nlohmann/json.hpp>

namespace brdfmap::service_test {

/// A fresh temporary directory, removed with its contents on destruction.
class TempDir {
 public:
  explicit TempDir(const std::string& prefix);
  ~TempDir();
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
  const std::string& path() const { return path_; }

 private:
  std::string path_;
};

/// brdfmapd as a child process. Starts it with `--host 127.0.0.1 --port 0 --data-dir DIR`
/// plus `args`, reads the port from its "listening" line and waits for /readyz.
class Daemon {
 public:
  Daemon(const std::string& data_dir, const std::vector<std::string>& args = {},
         const std::map<std::string, std::string>& env = {});
  ~Daemon();
  Daemon(const Daemon&) = delete;
  Daemon& operator=(const Daemon&) = delete;

  int port() const { return port_; }
  /// The daemon's process id (its threads are /proc/PID/task/*).
  pid_t pid() const { return pid_; }
  /// SIGTERM and wait; returns the exit status (or -1 when killed by a signal).
  int terminate();
  /// SIGKILL and wait (a crash).
  void kill_hard();
  /// The log (stderr) so far.
  std::string log() const;

 private:
  pid_t pid_ = -1;
  int port_ = 0;
  std::string log_path_;
};

/// Runs brdfmapd with `args` to completion (for --help and bad command lines).
struct RunResult {
  int exit_code = -1;
  std::string output;  ///< stdout and stderr
};
RunResult run_daemon(const std::vector<std::string>& args,
                     const std::map<std::string, std::string>& env = {});

/// Where the HTTP suite sends its requests.
struct Target {
  std::string host = "127.0.0.1";
  int port = 0;
  std::string token;    ///< sent as bearer token when not empty
  bool external = false;  ///< BRDFMAP_TEST_URL: no process control
};

/// The shared target: BRDFMAP_TEST_URL (+ BRDFMAP_TEST_TOKEN) when set, otherwise one
/// brdfmapd child started on first use for the whole test process.
const Target& suite_target();

/// A client for `target` with the bearer token set and generous timeouts.
std::unique_ptr<httplib::Client> make_client(const Target& target);
std::unique_ptr<httplib::Client> make_client(int port, const std::string& token = "");

/// A small gridded synthetic table (anisotropic GGX; theta 0..60 step 30, phi step 60: 324
/// samples) as CSV. `variant` changes the roughness, so different variants differ in bytes.
std::string synthetic_csv(int variant = 0);
/// The same table as a JSON table document.
std::string synthetic_json();

/// Query string of fit options that keep test fits short.
extern const char* const kFastFit;

/// Polls GET /v1/fits/ID until its status is finished (succeeded, failed, cancelled) or the
/// timeout passes; returns the last document.
nlohmann::json wait_finished(httplib::Client& client, const std::string& id,
                             std::chrono::seconds timeout = std::chrono::seconds(240));

/// Checks bodies against api/openapi.yaml (converted to JSON at build time).
class SpecChecker {
 public:
  static const SpecChecker& instance();

  /// Problems with a response: the status must be documented for the operation (or a
  /// `default` response exist), the media type must be listed, and a JSON body must match the
  /// schema. `path_template` as in the spec ("/v1/fits/{id}"). Empty = conforming.
  std::vector<std::string> check(const std::string& path_template, const std::string& method,
                                 const httplib::Result& result) const;

 private:
  SpecChecker();
  void check_schema(const nlohmann::json& schema, const nlohmann::json& value,
                    const std::string& where, std::vector<std::string>& errors) const;
  const nlohmann::json& resolve(const nlohmann::json& schema) const;
  nlohmann::json spec_;
};

/// Joins problems into one line for a Catch message.
std::string join_problems(const std::vector<std::string>& problems);

}  // namespace brdfmap::service_test
