#include "service_harness.h"

#include <fcntl.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <thread>

#include "json/table_io.h"
#include "synth/analytic_brdfs.h"
#include "synth/sample_table.h"

namespace brdfmap::service_test {
namespace fs = std::filesystem;

const char* const kFastFit = "quality=draft&M=6&N=6&max_outer_iterations=2";

namespace {

std::string daemon_path() { return std::string(BRDFMAP_BINARY_DIR) + "/server/daemon/brdfmapd"; }

std::string read_text(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

/// fork + exec brdfmapd with stdout to `out_path`, stderr to `err_path`.
pid_t spawn(const std::vector<std::string>& args, const std::map<std::string, std::string>& env,
            const std::string& out_path, const std::string& err_path) {
  const pid_t pid = ::fork();
  if (pid < 0) throw std::runtime_error("fork failed");
  if (pid == 0) {
    const int out = ::open(out_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0600);
    const int err = ::open(err_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0600);
    ::dup2(out, 1);
    ::dup2(err, 2);
    for (const auto& [name, value] : env) ::setenv(name.c_str(), value.c_str(), 1);
    std::vector<char*> argv;
    const std::string program = daemon_path();
    argv.push_back(const_cast<char*>(program.c_str()));
    for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    ::execv(program.c_str(), argv.data());
    ::_exit(127);
  }
  return pid;
}

int wait_exit(pid_t pid) {
  int status = 0;
  if (::waitpid(pid, &status, 0) != pid) return -1;
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

}  // namespace

TempDir::TempDir(const std::string& prefix) {
  std::string pattern = (fs::temp_directory_path() / (prefix + "-XXXXXX")).string();
  if (!::mkdtemp(pattern.data())) throw std::runtime_error("mkdtemp failed");
  path_ = pattern;
}

TempDir::~TempDir() {
  std::error_code ignored;
  fs::remove_all(path_, ignored);
}

Daemon::Daemon(const std::string& data_dir, const std::vector<std::string>& args,
               const std::map<std::string, std::string>& env) {
  std::vector<std::string> full = {"--host", "127.0.0.1", "--port", "0", "--data-dir", data_dir};
  full.insert(full.end(), args.begin(), args.end());
  // A fresh pair of files per start: a restart on the same data directory must not read the
  // previous process's "listening" line.
  static int starts = 0;
  const std::string stem = data_dir + "." + std::to_string(::getpid()) + "." + std::to_string(++starts);
  const std::string out_path = stem + ".stdout";
  log_path_ = stem + ".log";
  pid_ = spawn(full, env, out_path, log_path_);
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(30);
  while (port_ == 0) {
    const std::string out = read_text(out_path);
    const auto at = out.find("listening on http://127.0.0.1:");
    if (at != std::string::npos && out.find('\n', at) != std::string::npos) {
      port_ = std::atoi(out.c_str() + at + std::strlen("listening on http://127.0.0.1:"));
      break;
    }
    int status = 0;
    if (::waitpid(pid_, &status, WNOHANG) == pid_) {
      pid_ = -1;
      throw std::runtime_error("brdfmapd exited at start: " + read_text(log_path_));
    }
    if (std::chrono::steady_clock::now() > deadline) throw std::runtime_error("brdfmapd did not start");
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  // Bound and listening once /readyz answers 200 (the token never guards it).
  httplib::Client client("127.0.0.1", port_);
  while (true) {
    const auto res = client.Get("/readyz");
    if (res && res->status == 200) break;
    if (std::chrono::steady_clock::now() > deadline) throw std::runtime_error("brdfmapd not ready");
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
}

Daemon::~Daemon() {
  if (pid_ > 0) kill_hard();
}

int Daemon::terminate() {
  if (pid_ <= 0) return -1;
  ::kill(pid_, SIGTERM);
  const int code = wait_exit(pid_);
  pid_ = -1;
  return code;
}

void Daemon::kill_hard() {
  if (pid_ <= 0) return;
  ::kill(pid_, SIGKILL);
  wait_exit(pid_);
  pid_ = -1;
}

std::string Daemon::log() const { return read_text(log_path_); }

RunResult run_daemon(const std::vector<std::string>& args,
                     const std::map<std::string, std::string>& env) {
  TempDir dir("brdfmapd-run");
  const std::string out = dir.path() + "/out";
  const pid_t pid = spawn(args, env, out, out + ".err");
  RunResult result;
  result.exit_code = wait_exit(pid);
  result.output = read_text(out) + read_text(out + ".err");
  return result;
}

const Target& suite_target() {
  static const Target target = [] {
    Target t;
    if (const char* url = std::getenv("BRDFMAP_TEST_URL"); url && *url) {
      const std::string text = url;
      const std::string prefix = "http://";
      const auto colon = text.rfind(':');
      if (text.compare(0, prefix.size(), prefix) != 0 || colon < prefix.size()) {
        throw std::runtime_error("BRDFMAP_TEST_URL must look like http://127.0.0.1:8080");
      }
      t.host = text.substr(prefix.size(), colon - prefix.size());
      t.port = std::atoi(text.c_str() + colon + 1);
      if (const char* token = std::getenv("BRDFMAP_TEST_TOKEN")) t.token = token;
      t.external = true;
      return t;
    }
    // One daemon for the whole process, torn down when the process exits.
    static TempDir dir("brdfmapd-suite");
    static Daemon daemon(dir.path() + "/var", {"--workers", "2"});
    t.port = daemon.port();
    return t;
  }();
  return target;
}

std::unique_ptr<httplib::Client> make_client(int port, const std::string& token) {
  auto client = std::make_unique<httplib::Client>("127.0.0.1", port);
  client->set_connection_timeout(5, 0);
  client->set_read_timeout(180, 0);
  client->set_write_timeout(30, 0);
  if (!token.empty()) client->set_bearer_token_auth(token.c_str());
  return client;
}

std::unique_ptr<httplib::Client> make_client(const Target& target) {
  auto client = std::make_unique<httplib::Client>(target.host, target.port);
  client->set_connection_timeout(5, 0);
  client->set_read_timeout(180, 0);
  client->set_write_timeout(30, 0);
  if (!target.token.empty()) client->set_bearer_token_auth(target.token.c_str());
  return client;
}

std::string synthetic_csv(int variant) {
  GgxParameters parameters;
  parameters.alpha_x = 0.25 + 0.01 * variant;
  parameters.alpha_y = 0.15;
  parameters.rho_d = {0.2, 0.15, 0.1};
  const AnisotropicGgx ggx(parameters);
  const BrdfTable table = sample_table(ggx, SynthGrid::regular(30.0, 60.0, 60.0));
  return write_table(table, TableFormat::csv);
}

std::string synthetic_json() {
  const AnisotropicGgx ggx(GgxParameters{});
  const BrdfTable table = sample_table(ggx, SynthGrid::regular(30.0, 60.0, 60.0));
  return write_table(table, TableFormat::json);
}

nlohmann::json wait_finished(httplib::Client& client, const std::string& id,
                             std::chrono::seconds timeout) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  nlohmann::json doc;
  while (true) {
    const auto res = client.Get(("/v1/fits/" + id).c_str());
    if (!res || res->status != 200) throw std::runtime_error("GET /v1/fits/" + id + " failed");
    doc = nlohmann::json::parse(res->body);
    const std::string status = doc.at("status");
    if (status == "succeeded" || status == "failed" || status == "cancelled") return doc;
    if (std::chrono::steady_clock::now() > deadline) return doc;
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
}

std::string join_problems(const std::vector<std::string>& problems) {
  std::string out;
  for (const auto& p : problems) out += (out.empty() ? "" : "; ") + p;
  return out;
}

}  // namespace brdfmap::service_test
