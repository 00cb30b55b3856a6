// bench_service: a loopback load test of brdfmapd (issue 6), with cpp-httplib clients.
//   * fit throughput: 8 concurrent clients each post one UTIA-sized table (standard options)
//     and wait for it; fits per second = fits / wall time; a 503 (queue full) is retried after
//     0.5 s like a well-behaved client would.
//   * latency p50 / p99 and requests per second of GET /v1/fits/{id} (status), POST .../evaluate
//     (64 directions, JSON) and GET .../preview.png (cached after a warm-up request) at 1, 8 and
//     64 concurrent clients, one connection per request.
//   * a 64-client mix of every kind of request, with the daemon's memory sampled between rounds
//     of 1,000 requests (nothing in flight) next to the render cache's bytes and the jobs
//     listed, so growth is reported net of the bounded cache.
// Every scenario is bounded in request count and in time; only 127.0.0.1 is contacted. Any
// answer other than 2xx or the documented 503 back-pressure counts as an error.
//
// With --postgres the same fit scenario and 64-client mix run against two replicas
// (--store postgres) sharing one PostgreSQL cluster the bench starts itself (initdb + pg_ctl into
// a temporary folder, unix socket only); the mix's clients alternate between the replicas. After
// the mix, 5,000 more jobs that fail at once are stored and a list page (the first one and one
// 2,000 jobs down) and a status read are timed with 8 clients: the cost of a page must not grow
// with the jobs stored.
//
// Usage: bench_service --daemon PATH/TO/brdfmapd --fragments DIR [--plots DIR] [--quick]
//        [--postgres]
// Writes DIR/service.md (DIR/service_postgres.md with --postgres). The daemon is started on an ephemeral port with a temporary data
// directory and stopped with SIGTERM at the end.
#include <netinet/in.h>
#include <sys/socket.h>
#include <sys/time.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <httplib.h>

#include <algorithm>
#include <cmath>
#include <atomic>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <functional>
#include <memory>
#include <mutex>
#include <set>
#include <nlohmann/json.hpp>
#include <string>
#include <thread>
#include <vector>

#include "common/bench_support.h"
#include "store/postgres_server.h"
#include "json/table_io.h"
#include "suite/material_suite.h"

extern char** environ;

using namespace brdfmap;
using namespace brdfmap::bench;

namespace {

struct Daemon {
  pid_t pid = -1;
  int port = 0;
  std::string data_dir;
};

/// Starts brdfmapd and waits for its "listening" line (at most 20 s).
bool start_daemon(const std::string& binary, Daemon& daemon, std::string& error,
                  const std::vector<std::string>& extra_args = {}) {
  char dir_template[] = "/tmp/brdfmap-bench-XXXXXX";
  if (!mkdtemp(dir_template)) {
    error = "cannot create a temporary data directory";
    return false;
  }
  daemon.data_dir = dir_template;
  int fds[2];
  if (pipe(fds) != 0) {
    error = "pipe failed";
    return false;
  }
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_adddup2(&actions, fds[1], STDOUT_FILENO);
  posix_spawn_file_actions_addclose(&actions, fds[0]);
  std::vector<std::string> args{binary, "--host", "127.0.0.1", "--port", "0", "--data-dir",
                                daemon.data_dir, "--log-level", "warn"};
  args.insert(args.end(), extra_args.begin(), extra_args.end());
  std::vector<char*> argv;
  for (std::string& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  const int rc = posix_spawn(&daemon.pid, binary.c_str(), &actions, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  close(fds[1]);
  if (rc != 0) {
    close(fds[0]);
    error = "cannot start " + binary + ": " + std::strerror(rc);
    return false;
  }
  std::string text;
  const double deadline = now_seconds() + 20.0;
  char buffer[256];
  while (now_seconds() < deadline) {
    const ssize_t n = read(fds[0], buffer, sizeof buffer);
    if (n <= 0) break;
    text.append(buffer, n);
    const auto pos = text.find("listening on http://127.0.0.1:");
    if (pos != std::string::npos && text.find('\n', pos) != std::string::npos) {
      daemon.port = std::stoi(text.substr(pos + std::strlen("listening on http://127.0.0.1:")));
      break;
    }
  }
  close(fds[0]);  // the daemon's later stdout writes go nowhere (log level warn keeps it quiet)
  if (daemon.port == 0) {
    error = "brdfmapd did not report a listening port: " + text;
    return false;
  }
  return true;
}

void stop_daemon(Daemon& daemon) {
  if (daemon.pid > 0) {
    kill(daemon.pid, SIGTERM);
    int status = 0;
    waitpid(daemon.pid, &status, 0);
    daemon.pid = -1;
  }
  if (!daemon.data_dir.empty()) {
    std::error_code ec;
    std::filesystem::remove_all(daemon.data_dir, ec);
  }
}

double percentile(std::vector<double> values, double q) {
  if (values.empty()) return 0.0;
  std::sort(values.begin(), values.end());
  const std::size_t i = static_cast<std::size_t>(std::min<double>(
      values.size() - 1, std::max(0.0, std::ceil(q * values.size()) - 1.0)));
  return values[i];
}

struct LoadResult {
  std::vector<double> latency;
  int ok = 0, back_pressure = 0, errors = 0;
  double wall = 0.0;
  std::string first_error;
};

/// `clients` threads, each with its own client, issue `request` until `total` requests are done
/// or `budget` seconds have passed; `keep_alive`: each client keeps one connection (else
/// httplib's default, a new connection per request).
LoadResult run_load(int port, int clients, int total, double budget,
                    const std::function<httplib::Result(httplib::Client&)>& request,
                    bool keep_alive = false) {
  LoadResult result;
  std::mutex mutex;
  std::atomic<int> issued{0};
  const double start = now_seconds();
  auto worker = [&] {
    httplib::Client client("127.0.0.1", port);
    client.set_connection_timeout(10, 0);
    client.set_read_timeout(30, 0);
    client.set_keep_alive(keep_alive);
    while (issued.fetch_add(1) < total && now_seconds() - start < budget) {
      const double t0 = now_seconds();
      const httplib::Result r = request(client);
      const double dt = now_seconds() - t0;
      std::lock_guard<std::mutex> lock(mutex);
      if (r && r->status >= 200 && r->status < 300) {
        ++result.ok;
        result.latency.push_back(dt);
      } else if (r && r->status == 503) {
        ++result.back_pressure;
      } else {
        ++result.errors;
        if (result.first_error.empty()) {
          result.first_error = r ? format("HTTP %d: %.200s", r->status, r->body.c_str())
                                 : "transport error " + httplib::to_string(r.error());
        }
      }
    }
  };
  std::vector<std::thread> pool;
  for (int c = 0; c < clients; ++c) pool.emplace_back(worker);
  for (std::thread& t : pool) t.join();
  result.wall = now_seconds() - start;
  return result;
}

/// TcpExt ListenOverflows of the host (/proc/net/netstat): SYNs dropped because a listen queue
/// was full; each one costs the client a ~1 s retransmission. -1 when unavailable.
long listen_overflows() {
  std::FILE* f = std::fopen("/proc/net/netstat", "r");
  if (!f) return -1;
  char header[8192], values[8192];
  long result = -1;
  while (std::fgets(header, sizeof header, f) && std::fgets(values, sizeof values, f)) {
    if (std::strncmp(header, "TcpExt:", 7) != 0) continue;
    std::vector<std::string> names, numbers;
    for (char* t = std::strtok(header, " \n"); t; t = std::strtok(nullptr, " \n")) names.push_back(t);
    for (char* t = std::strtok(values, " \n"); t; t = std::strtok(nullptr, " \n")) numbers.push_back(t);
    for (std::size_t i = 0; i < names.size() && i < numbers.size(); ++i) {
      if (names[i] == "ListenOverflows") result = std::stol(numbers[i]);
    }
  }
  std::fclose(f);
  return result;
}

/// VmRSS and VmHWM (peak) of a process in MiB, from /proc/PID/status; -1 when unavailable.
std::pair<double, double> rss_mib(pid_t pid) {
  std::FILE* f = std::fopen(("/proc/" + std::to_string(pid) + "/status").c_str(), "r");
  if (!f) return {-1.0, -1.0};
  double rss = -1.0, hwm = -1.0;
  char line[256];
  while (std::fgets(line, sizeof line, f)) {
    long kb = 0;
    if (std::sscanf(line, "VmRSS: %ld kB", &kb) == 1) rss = kb / 1024.0;
    if (std::sscanf(line, "VmHWM: %ld kB", &kb) == 1) hwm = kb / 1024.0;
  }
  std::fclose(f);
  return {rss, hwm};
}

/// RssAnon of a process in MiB (heap, stacks; not the mapped libraries); -1 when unavailable.
double anon_rss_mib(pid_t pid) {
  std::FILE* f = std::fopen(("/proc/" + std::to_string(pid) + "/status").c_str(), "r");
  if (!f) return -1.0;
  double anon = -1.0;
  char line[256];
  while (std::fgets(line, sizeof line, f)) {
    long kb = 0;
    if (std::sscanf(line, "RssAnon: %ld kB", &kb) == 1) anon = kb / 1024.0;
  }
  std::fclose(f);
  return anon;
}

/// CPU seconds (utime + stime, /proc/PID/stat) a process has used so far; 0 when it is gone.
double cpu_seconds(pid_t pid) {
  std::FILE* f = std::fopen(("/proc/" + std::to_string(pid) + "/stat").c_str(), "r");
  if (!f) return 0.0;
  char line[1024];
  const bool read = std::fgets(line, sizeof line, f) != nullptr;
  std::fclose(f);
  if (!read) return 0.0;
  // pid (comm) state ppid ...: comm may hold spaces, so count fields after the last ')'.
  const char* rest = std::strrchr(line, ')');
  if (!rest) return 0.0;
  unsigned long long utime = 0, stime = 0;
  if (std::sscanf(rest + 1, " %*c %*d %*d %*d %*d %*d %*u %*u %*u %*u %*u %llu %llu", &utime,
                  &stime) != 2) {
    return 0.0;
  }
  return static_cast<double>(utime + stime) / static_cast<double>(sysconf(_SC_CLK_TCK));
}

/// The parent pid of a process (/proc/PID/stat); -1 when unavailable.
pid_t parent_pid(pid_t pid) {
  std::FILE* f = std::fopen(("/proc/" + std::to_string(pid) + "/stat").c_str(), "r");
  if (!f) return -1;
  char line[1024];
  const bool read = std::fgets(line, sizeof line, f) != nullptr;
  std::fclose(f);
  const char* rest = read ? std::strrchr(line, ')') : nullptr;
  int ppid = -1;
  if (!rest || std::sscanf(rest + 1, " %*c %d", &ppid) != 1) return -1;
  return ppid;
}

/// A process and every process it started (one level, as PostgreSQL's postmaster starts its
/// backends): their CPU seconds so far, summed. A backend that exited meanwhile is not counted.
double cpu_seconds_with_children(pid_t parent) {
  double total = cpu_seconds(parent);
  for (const auto& entry : std::filesystem::directory_iterator("/proc")) {
    const std::string name = entry.path().filename().string();
    if (name.find_first_not_of("0123456789") != std::string::npos) continue;
    const pid_t pid = static_cast<pid_t>(std::stol(name));
    if (parent_pid(pid) == parent) total += cpu_seconds(pid);
  }
  return total;
}

/// Busy and total CPU seconds of the whole machine so far (the "cpu" line of /proc/stat).
std::pair<double, double> machine_cpu_seconds() {
  std::FILE* f = std::fopen("/proc/stat", "r");
  if (!f) return {0.0, 0.0};
  unsigned long long user = 0, nice = 0, system = 0, idle = 0, iowait = 0, irq = 0, softirq = 0,
                     steal = 0;
  const int n = std::fscanf(f, "cpu %llu %llu %llu %llu %llu %llu %llu %llu", &user, &nice,
                            &system, &idle, &iowait, &irq, &softirq, &steal);
  std::fclose(f);
  if (n != 8) return {0.0, 0.0};
  const double tick = static_cast<double>(sysconf(_SC_CLK_TCK));
  const double busy = static_cast<double>(user + nice + system + irq + softirq + steal) / tick;
  return {busy, busy + static_cast<double>(idle + iowait) / tick};
}

/// The postmaster's pid of the cluster a libpq connection string points at ("host=DIR ..."):
/// the first line of DIR/data/postmaster.pid; -1 when unavailable.
pid_t postmaster_pid(const std::string& conninfo) {
  const auto at = conninfo.find("host=");
  if (at == std::string::npos) return -1;
  const std::string dir = conninfo.substr(at + 5, conninfo.find(' ', at) - at - 5);
  std::FILE* f = std::fopen((dir + "/data/postmaster.pid").c_str(), "r");
  if (!f) return -1;
  int pid = -1;
  if (std::fscanf(f, "%d", &pid) != 1) pid = -1;
  std::fclose(f);
  return pid;
}

/// One gauge of GET /metrics ("brdfmap_render_cache_bytes"), asked through `c`; -1 when
/// unavailable.
double metric_gauge(httplib::Client& c, const std::string& name) {
  const httplib::Result r = c.Get("/metrics");
  if (!r || r->status != 200) return -1.0;
  const auto pos = r->body.find("\n" + name + " ");
  if (pos == std::string::npos) return -1.0;
  return std::atof(r->body.c_str() + pos + 1 + name.size() + 1);
}

/// One duration of a response's Server-Timing header ("app;dur=0.734, db;dur=0.512"), in ms;
/// -1 when the header or that name is absent.
double server_timing_part(const httplib::Response& res, const std::string& name) {
  const std::string header = res.get_header_value("Server-Timing");
  const std::string key = name + ";dur=";
  for (std::size_t at = header.find(key); at != std::string::npos; at = header.find(key, at + 1)) {
    if (at == 0 || header[at - 1] == ' ' || header[at - 1] == ',') {
      return std::atof(header.c_str() + at + key.size());
    }
  }
  return -1.0;
}

std::string job_status(httplib::Client& client, const std::string& id) {
  const httplib::Result r = client.Get(("/v1/fits/" + id).c_str());
  if (!r || r->status != 200) return "unreachable";
  return nlohmann::json::parse(r->body).value("status", "unknown");
}

}  // namespace

/// A blocking loopback socket to the daemon (-1 on failure).
int connect_loopback(int port) {
  const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
  if (fd < 0) return -1;
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_port = htons(static_cast<uint16_t>(port));
  addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  if (::connect(fd, reinterpret_cast<sockaddr*>(&addr), sizeof addr) != 0) {
    ::close(fd);
    return -1;
  }
  return fd;
}

/// Sends `head`, then `piece` over and over until `total` bytes or the daemon stops reading.
/// Returns the bytes of the answer's status line ("" when none).
std::string push_until_refused(int port, const std::string& head, const std::string& piece,
                               std::size_t total) {
  const int fd = connect_loopback(port);
  if (fd < 0) return "";
  timeval timeout{5, 0};
  ::setsockopt(fd, SOL_SOCKET, SO_SNDTIMEO, &timeout, sizeof timeout);
  ::setsockopt(fd, SOL_SOCKET, SO_RCVTIMEO, &timeout, sizeof timeout);
  auto send_all = [fd](const std::string& bytes) {
    std::size_t sent = 0;
    while (sent < bytes.size()) {
      const ssize_t n = ::send(fd, bytes.data() + sent, bytes.size() - sent, MSG_NOSIGNAL);
      if (n <= 0) return false;
      sent += static_cast<std::size_t>(n);
    }
    return true;
  };
  bool open = send_all(head);
  for (std::size_t sent = 0; open && sent < total; sent += piece.size()) open = send_all(piece);
  char answer[64] = {0};
  const ssize_t n = ::recv(fd, answer, sizeof answer - 1, 0);
  ::close(fd);
  const std::string text = n > 0 ? std::string(answer, static_cast<std::size_t>(n)) : "";
  return text.substr(0, text.find('\r'));
}

/// The daemon's VmRSS while `attack` runs (sampled every 50 ms) and 10 s after it.
struct HostileMemory {
  double idle = 0, peak = 0, after = 0;
  std::string answer;
};
HostileMemory measure_hostile(pid_t pid, const std::function<std::string()>& attack) {
  HostileMemory m;
  m.idle = rss_mib(pid).first;
  std::atomic<bool> running{true};
  std::atomic<double> peak{m.idle};
  std::thread sampler([&] {
    while (running) {
      const double now = rss_mib(pid).first;
      if (now > peak) peak = now;
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
  });
  m.answer = attack();
  std::this_thread::sleep_for(std::chrono::seconds(10));
  running = false;
  sampler.join();
  m.peak = peak;
  m.after = rss_mib(pid).first;
  return m;
}

int main(int argc, char** argv) {
  std::string daemon_path, fragments = ".";
  bool quick = false, postgres = false;
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    if (arg == "--daemon" && i + 1 < argc) daemon_path = argv[++i];
    else if (arg == "--fragments" && i + 1 < argc) fragments = argv[++i];
    else if (arg == "--plots" && i + 1 < argc) ++i;  // accepted for a uniform command line
    else if (arg == "--quick") quick = true;
    else if (arg == "--postgres") postgres = true;
    else {
      std::fprintf(stderr, "usage: %s --daemon PATH [--fragments DIR] [--quick] [--postgres]\n",
                   argv[0]);
      return 2;
    }
  }
  const std::string fragment = fragments + (postgres ? "/service_postgres.md" : "/service.md");
  std::string out = postgres ? "## Service load on two PostgreSQL replicas (loopback)\n\n"
                             : "## Service load (loopback)\n\n";
  Daemon daemon, second;  // `second`: the other PostgreSQL replica (--postgres only)
  std::string error;
  std::unique_ptr<brdfmap::testing::PostgresServer> database;
  if (postgres && !daemon_path.empty()) {
    try {
      database = std::make_unique<brdfmap::testing::PostgresServer>();
      database->create_database("brdfmap_bench");
      ::setenv("BRDFMAP_DATABASE_URL", database->conninfo("brdfmap_bench").c_str(), 1);
    } catch (const std::exception& e) {
      error = std::string("cannot start PostgreSQL: ") + e.what();
    }
  }
  const auto replica_args = [&](const char* name) {
    return postgres ? std::vector<std::string>{"--store", "postgres", "--replica-id", name}
                    : std::vector<std::string>{};
  };
  if (daemon_path.empty() || !error.empty() ||
      !start_daemon(daemon_path, daemon, error, replica_args("bench-a")) ||
      (postgres && !start_daemon(daemon_path, second, error, replica_args("bench-b")))) {
    out += "Not measured: " + (daemon_path.empty() ? std::string("no --daemon given") : error) +
           "\n\n";
    write_text_file(fragment, out);
    std::printf("%s", out.c_str());
    stop_daemon(daemon);
    stop_daemon(second);
    return 0;
  }
  // The mix's clients alternate between the replicas; every other scenario talks to the first.
  const std::vector<int> mix_ports =
      postgres ? std::vector<int>{daemon.port, second.port} : std::vector<int>{daemon.port};
  const std::vector<SuiteMaterial> materials = suite_materials();
  const BrdfTable table = sample_case(*materials[1].truth, SynthGrid::utia(), false, 11);
  const std::string upload = write_table(table, TableFormat::utia);
  const std::string fit_path = "/v1/fits?format=utia&quality=standard&name=bench";
  bool all_clean = true;

  // --- Fit throughput --------------------------------------------------------------------
  const int fit_clients = quick ? 2 : 8;
  std::mutex ids_mutex;
  std::vector<std::string> ids;
  // While the fits run, one client asks for a job's status every 20 ms (a new connection each
  // time, like a polling script): the latency a user sees while both workers are busy.
  std::atomic<bool> fits_done{false};
  std::vector<double> busy_status;
  std::thread prober([&] {
    while (!fits_done.load()) {
      std::string probe_id;
      {
        std::lock_guard<std::mutex> lock(ids_mutex);
        if (!ids.empty()) probe_id = ids.front();
      }
      if (!probe_id.empty()) {
        httplib::Client c("127.0.0.1", daemon.port);
        const double t0 = now_seconds();
        const httplib::Result r = c.Get(("/v1/fits/" + probe_id).c_str());
        const double t1 = now_seconds();
        if (r && r->status == 200) busy_status.push_back(t1 - t0);
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
  });
  LoadResult fits = run_load(daemon.port, fit_clients, fit_clients, 240.0, [&](httplib::Client& c) {
    for (;;) {
      httplib::Result r = c.Post(fit_path.c_str(), upload, "application/octet-stream");
      if (r && r->status == 503) {
        std::this_thread::sleep_for(std::chrono::milliseconds(500));
        continue;
      }
      if (!r || r->status != 202) return r;
      const std::string id = nlohmann::json::parse(r->body).value("id", "");
      {
        std::lock_guard<std::mutex> lock(ids_mutex);
        ids.push_back(id);
      }
      for (;;) {
        const std::string s = job_status(c, id);
        if (s != "queued" && s != "running") break;
        std::this_thread::sleep_for(std::chrono::milliseconds(50));
      }
      return r;
    }
  });
  fits_done = true;
  prober.join();
  int succeeded = 0;
  {
    httplib::Client c("127.0.0.1", daemon.port);
    for (const std::string& id : ids) succeeded += job_status(c, id) == "succeeded" ? 1 : 0;
  }
  if (postgres) {
    out += "Two replicas (`--store postgres`, replica ids bench-a and bench-b) on one PostgreSQL "
           "15 cluster started for the run (unix socket, temporary folder); the fits are posted "
           "to the first replica, and any replica may run them.\n\n";
  }
  out += format("Daemon: default options (2 fit workers = cores, queue 64, 64 HTTP threads, 2 render slots = cores), "
                "ephemeral port, temporary data directory.\n\n"
                "**Fit throughput:** %d clients each posted one UTIA-sized table (82,944 pairs, "
                "`standard`) and polled it: %d of %zu fits succeeded in %.2f s wall = **%.2f "
                "fits/s**; HTTP errors %d.\n\n",
                fit_clients, succeeded, ids.size(), fits.wall, succeeded / fits.wall, fits.errors);
  if (!busy_status.empty()) {
    const double p99 = percentile(busy_status, 0.99);
    out += format("**Status under fit load:** meanwhile one client asked for a job's status every "
                  "20 ms on a new connection: %zu answers, p50 %.2f ms, p99 %.2f ms (both fit "
                  "workers busy; they run at a lower scheduling priority than the HTTP threads). "
                  "Goal (issue 13): status p99 <= 10 ms under fit load: **%s**.\n\n",
                  busy_status.size(), 1e3 * percentile(busy_status, 0.5), 1e3 * p99,
                  p99 <= 0.010 ? "met" : "MISSED");
  }
  if (fits.errors > 0 || succeeded != static_cast<int>(ids.size())) all_clean = false;
  if (ids.empty() || succeeded == 0) {
    out += "No fit succeeded, so the latency scenarios were not run" +
           (fits.first_error.empty() ? std::string(".") : ": " + fits.first_error) + "\n\n";
    write_text_file(fragment, out);
    std::printf("%s", out.c_str());
    stop_daemon(daemon);
    stop_daemon(second);
    return 0;
  }
  std::string id;
  {
    httplib::Client c("127.0.0.1", daemon.port);
    for (const std::string& candidate : ids) {
      if (job_status(c, candidate) == "succeeded") {
        id = candidate;
        break;
      }
    }
  }

  // --- Latency scenarios ---------------------------------------------------------------
  nlohmann::json directions = nlohmann::json::array();
  for (int i = 0; i < 64; ++i) {
    directions.push_back({5.0 + (i % 8) * 9.0, (i * 37) % 360, 5.0 + (i / 8) * 9.0, (i * 91) % 360});
  }
  const std::string evaluate_body = nlohmann::json{{"directions", directions}}.dump();
  const std::string status_path = "/v1/fits/" + id;
  const std::string evaluate_path = status_path + "/evaluate";
  const std::string preview_path = status_path + "/preview.png?size=256&light=30,45";
  {
    httplib::Client c("127.0.0.1", daemon.port);
    c.Get(preview_path.c_str());  // warm the render cache
  }
  struct Endpoint {
    const char* name;
    std::function<httplib::Result(httplib::Client&)> request;
  };
  const std::vector<Endpoint> endpoints{
      {"status `GET /v1/fits/{id}`", [&](httplib::Client& c) { return c.Get(status_path.c_str()); }},
      {"evaluate `POST .../evaluate` (64 directions)",
       [&](httplib::Client& c) {
         return c.Post(evaluate_path.c_str(), evaluate_body, "application/json");
       }},
      {"cached preview `GET .../preview.png?size=256`",
       [&](httplib::Client& c) { return c.Get(preview_path.c_str()); }},
  };
  MarkdownTable latency({"endpoint", "clients", "requests ok", "503", "errors", "req/s",
                         "p50 ms", "p99 ms", "listen overflows"});
  std::string error_notes;
  // Why not with --postgres: the single-endpoint scenarios measure the HTTP layer, the same for
  // both stores; the mix below is what the two-replica goals are about.
  for (const Endpoint& e : postgres ? std::vector<Endpoint>{} : endpoints) {
    for (int clients : {1, 8, 64}) {
      const int total = quick ? 50 : 1000;
      const long overflows_before = listen_overflows();
      const LoadResult r = run_load(daemon.port, clients, total, quick ? 2.0 : 6.0, e.request);
      const long overflows = overflows_before >= 0 ? listen_overflows() - overflows_before : -1;
      latency.add_row({e.name, std::to_string(clients), std::to_string(r.ok),
                       std::to_string(r.back_pressure), std::to_string(r.errors),
                       format("%.0f", r.ok / r.wall), format("%.2f", 1e3 * percentile(r.latency, 0.5)),
                       format("%.2f", 1e3 * percentile(r.latency, 0.99)),
                       overflows >= 0 ? std::to_string(overflows) : "n/a"});
      if (r.errors > 0) {
        all_clean = false;
        error_notes += format("- %s at %d clients: %s\n", e.name, clients, r.first_error.c_str());
      }
    }
  }
  if (!postgres) out += "**Latency** (one connection per request; each scenario stops after 1,000 requests or "
         "6 s; no fit running meanwhile). `listen overflows` is the host's TcpExt ListenOverflows "
         "counter during the scenario: connection attempts the kernel dropped because the "
         "daemon's listen queue was full; the client's SYN is then retransmitted after about "
         "1 s, which is what a p99 near 1,000 ms shows.\n\n" + latency.str() + "\n";
  if (!error_notes.empty()) out += "Errors seen:\n\n" + error_notes + "\n";

  // --- Mixed load: 64 clients, every kind of request at once, memory tracked ---------------
  {
    const BrdfTable small = sample_case(*materials[0].truth, SynthGrid::regular(15.0, 75.0, 30.0), false, 5);
    const std::string small_upload = write_table(small, TableFormat::csv);
    const int total = quick ? 300 : 6000;
    const int checkpoint = quick ? 100 : 1000;
    struct Kind {
      const char* name;
      int share;  // out of 100
    };
    const std::vector<Kind> kinds{{"status", 35}, {"evaluate", 20}, {"preview (uncached)", 15},
                                  {"list", 10}, {"upload + delete", 10}, {"plot / table", 10}};
    std::vector<std::vector<double>> kind_latency(kinds.size());
    // Per answered request of each kind: the daemon's Server-Timing (app = its handler, db = the
    // part spent on the job database, both ms; -1 when the header or the part is absent) next
    // to the latency the client saw.
    struct Timing {
      double latency_ms, app_ms, db_ms;
      double started;  ///< seconds since the mix began
    };
    std::vector<std::vector<Timing>> kind_timing(kinds.size());
    std::vector<int> ok(kinds.size(), 0), busy(kinds.size(), 0), failed(kinds.size(), 0);
    std::string first_failure;
    std::mutex mutex;
    std::atomic<int> issued{0};
    std::atomic<bool> finished{false};
    // Memory between rounds of `checkpoint` requests, with no request in flight: a sample taken
    // mid-load also counts the buffers of the renders and tables being answered at that instant
    // (tens of MiB with 64 clients), which says nothing about growth.
    struct MemoryPoint {
      int requests;
      double rss, anon, cache_mib, jobs;
    };
    std::vector<MemoryPoint> memory_at;
    const auto before = rss_mib(daemon.pid);
    double rss_peak_sampled = before.first;
    std::thread sampler([&] {
      while (!finished) {
        const auto now = rss_mib(daemon.pid);
        {
          std::lock_guard<std::mutex> lock(mutex);
          rss_peak_sampled = std::max(rss_peak_sampled, now.first);
        }
        std::this_thread::sleep_for(std::chrono::milliseconds(100));
      }
    });
    const double start = now_seconds();
    // One client (one keep-alive connection) and one random stream per worker for the whole mix.
    std::vector<std::unique_ptr<httplib::Client>> clients;
    std::vector<std::uint64_t> states;
    for (int c = 0; c < 64; ++c) {
      clients.push_back(std::make_unique<httplib::Client>("127.0.0.1", mix_ports[c % mix_ports.size()]));
      clients.back()->set_connection_timeout(10, 0);
      clients.back()->set_read_timeout(60, 0);
      // Why: httplib's client opens a new connection per request unless told otherwise.
      clients.back()->set_keep_alive(true);
      states.push_back(0x9e3779b97f4a7c15ull * (c + 1));
    }
    auto worker = [&](int seed, int round_end) {
      httplib::Client& client = *clients[seed];
      std::uint64_t& state = states[seed];
      auto next_random = [&state] {
        state ^= state << 13;
        state ^= state >> 7;
        state ^= state << 17;
        return state;
      };
      for (int n = issued.fetch_add(1); n < round_end && now_seconds() - start < 240.0;
           n = issued.fetch_add(1)) {
        const int pick = static_cast<int>(next_random() % 100);
        std::size_t kind = 0;
        for (int acc = 0; kind < kinds.size(); ++kind) {
          acc += kinds[kind].share;
          if (pick < acc) break;
        }
        const std::string& job = ids[next_random() % ids.size()];
        const double t0 = now_seconds();
        httplib::Result r = [&]() -> httplib::Result {
          switch (kind) {
            case 0: return client.Get(("/v1/fits/" + job).c_str());
            case 1:
              return client.Post(("/v1/fits/" + job + "/evaluate").c_str(), evaluate_body,
                                 "application/json");
            case 2: {
              // A light and size not asked before: a cache miss and a render.
              const int size = 128 << (next_random() % 3);
              const std::string light = format("%d,%d", static_cast<int>(next_random() % 70),
                                               static_cast<int>(next_random() % 360));
              return client.Get(("/v1/fits/" + job + "/preview.png?size=" + std::to_string(size) +
                                 "&light=" + light).c_str());
            }
            case 3: return client.Get("/v1/fits?limit=100");
            case 4: {
              httplib::Result posted =
                  client.Post("/v1/fits?format=csv&quality=draft&name=mixed", small_upload, "text/csv");
              if (posted && posted->status == 202) {
                const std::string new_id = nlohmann::json::parse(posted->body).value("id", "");
                httplib::Result removed = client.Delete(("/v1/fits/" + new_id).c_str());
                if (!removed || removed->status >= 300) return removed;
              }
              return posted;
            }
            default:
              return (next_random() % 2)
                         ? client.Get(("/v1/fits/" + job + "/plots/distribution.png").c_str())
                         : client.Get(("/v1/fits/" + job + "/table?format=csv").c_str());
          }
        }();
        const double dt = now_seconds() - t0;
        std::lock_guard<std::mutex> lock(mutex);
        if (r && r->status >= 200 && r->status < 300) {
          ++ok[kind];
          kind_latency[kind].push_back(dt);
          kind_timing[kind].push_back({1e3 * dt, server_timing_part(*r, "app"),
                                       server_timing_part(*r, "db"), t0 - start});
        } else if (r && r->status == 503) {
          ++busy[kind];
        } else {
          ++failed[kind];
          if (first_failure.empty()) {
            first_failure = format("%s: ", kinds[kind].name) +
                            (r ? format("HTTP %d: %.200s", r->status, r->body.c_str())
                               : "transport error " + httplib::to_string(r.error()));
          }
        }
      }
      // The claim that ended the loop belongs to the next round.
      issued.fetch_sub(1);
    };
    // CPU seconds used while the rounds run (the quiet samples between them left out): each
    // daemon, the database cluster, this bench (its 64 client threads and the memory sampler)
    // and the whole machine, whose other processes share the cores.
    const pid_t postmaster = database ? postmaster_pid(database->conninfo("brdfmap_bench")) : -1;
    struct CpuUse {
      double first = 0, second = 0, database = 0, bench = 0, busy = 0, total = 0;
    };
    const auto cpu_now = [&] {
      const auto machine = machine_cpu_seconds();
      return CpuUse{cpu_seconds(daemon.pid), second.pid > 0 ? cpu_seconds(second.pid) : 0.0,
                    postmaster > 0 ? cpu_seconds_with_children(postmaster) : 0.0,
                    cpu_seconds(::getpid()), machine.first, machine.second};
    };
    CpuUse cpu_used;
    double quiet_seconds = 0.0;
    for (int round_end = checkpoint; round_end <= total; round_end += checkpoint) {
      std::vector<std::thread> pool;
      const CpuUse round_start = cpu_now();
      for (int c = 0; c < 64; ++c) pool.emplace_back(worker, c, round_end);
      for (std::thread& t : pool) t.join();
      const CpuUse round_stop = cpu_now();
      cpu_used.first += round_stop.first - round_start.first;
      cpu_used.second += round_stop.second - round_start.second;
      cpu_used.database += round_stop.database - round_start.database;
      cpu_used.bench += round_stop.bench - round_start.bench;
      cpu_used.busy += round_stop.busy - round_start.busy;
      cpu_used.total += round_stop.total - round_start.total;
      const double quiet_start = now_seconds();
      std::this_thread::sleep_for(std::chrono::milliseconds(300));
      // Through a mix client's own connection: with the embedded store the 64 connections
      // hold all 64 connection threads, and a new one would wait for a thread.
      const double cache = metric_gauge(*clients[0], "brdfmap_render_cache_bytes");
      memory_at.push_back({std::min(issued.load(), round_end), rss_mib(daemon.pid).first,
                           anon_rss_mib(daemon.pid), cache >= 0 ? cache / (1024.0 * 1024.0) : -1.0,
                           metric_gauge(*clients[0], "brdfmap_jobs_stored")});
      quiet_seconds += now_seconds() - quiet_start;
      if (now_seconds() - start >= 240.0) break;
    }
    const double wall = now_seconds() - start - quiet_seconds;
    finished = true;
    sampler.join();
    const auto after = rss_mib(daemon.pid);
    MarkdownTable mixed({"request", "ok", "503", "errors", "p50 ms", "p99 ms"});
    std::vector<double> all;
    int all_failed = 0;
    for (std::size_t k = 0; k < kinds.size(); ++k) {
      mixed.add_row({kinds[k].name, std::to_string(ok[k]), std::to_string(busy[k]),
                     std::to_string(failed[k]), format("%.2f", 1e3 * percentile(kind_latency[k], 0.5)),
                     format("%.2f", 1e3 * percentile(kind_latency[k], 0.99))});
      all.insert(all.end(), kind_latency[k].begin(), kind_latency[k].end());
      all_failed += failed[k];
    }
    mixed.add_row({"all", std::to_string(all.size()), "", std::to_string(all_failed),
                   format("%.2f", 1e3 * percentile(all, 0.5)), format("%.2f", 1e3 * percentile(all, 0.99))});
    // Where the time of the status and list reads went: in the daemon's handler (of that, on
    // the database) or outside it (the kernel's queues, waiting for a CPU, reading the request
    // and writing the answer, the client's own thread).
    MarkdownTable where({"request", "latency p50 / p99 ms", "handler p50 / p99 ms",
                         "database p50 / p99 ms", "outside the handler p50 / p99 ms",
                         "slowest 1 %: mean latency / handler / database ms",
                         "slowest 1 %: in how many 0.1 s windows"});
    for (const std::size_t k : {std::size_t{0}, std::size_t{3}}) {
      std::vector<double> seen, app, db, outside;
      for (const Timing& t : kind_timing[k]) {
        seen.push_back(t.latency_ms);
        if (t.app_ms >= 0) {
          app.push_back(t.app_ms);
          outside.push_back(t.latency_ms - t.app_ms);
        }
        if (t.db_ms >= 0) db.push_back(t.db_ms);
      }
      const auto pair = [](const std::vector<double>& v) {
        return v.empty() ? std::string("n/a")
                         : format("%.2f / %.2f", percentile(v, 0.5), percentile(v, 0.99));
      };
      // The slowest 1 % of the requests by latency, and what the daemon said of them.
      std::vector<Timing> slowest = kind_timing[k];
      std::sort(slowest.begin(), slowest.end(),
                [](const Timing& a, const Timing& b) { return a.latency_ms > b.latency_ms; });
      if (!slowest.empty()) slowest.resize(std::max<std::size_t>(1, slowest.size() / 100));
      double sum_latency = 0, sum_app = 0, sum_db = 0;
      // Whether the slowest requests bunch up (a periodic stall: a poll, a checkpoint) or are
      // spread over the mix (waiting for a CPU throughout): the distinct 0.1 s windows in which
      // they were sent.
      std::set<long> windows;
      for (const Timing& t : slowest) {
        windows.insert(static_cast<long>(std::floor(t.started / 0.1)));
        sum_latency += t.latency_ms;
        sum_app += std::max(0.0, t.app_ms);
        sum_db += std::max(0.0, t.db_ms);
      }
      const double n = std::max<std::size_t>(1, slowest.size());
      where.add_row({kinds[k].name, pair(seen), pair(app), pair(db), pair(outside),
                     app.empty() ? "n/a"
                                 : format("%.1f / %.1f / %.1f", sum_latency / n, sum_app / n, sum_db / n),
                     format("%zu of %zu", windows.size(), slowest.size())});
    }
    std::string growth;
    for (const MemoryPoint& m : memory_at) {
      growth += format("%s%d: %.0f", growth.empty() ? "" : ", ", m.requests, m.rss);
    }
    MarkdownTable memory({"requests", "VmRSS MiB", "anonymous MiB", "render cache MiB",
                          "jobs listed", "VmRSS - cache MiB"});
    for (const MemoryPoint& m : memory_at) {
      memory.add_row({std::to_string(m.requests), format("%.1f", m.rss), format("%.1f", m.anon),
                      format("%.1f", m.cache_mib), format("%.0f", m.jobs),
                      format("%.1f", m.rss - m.cache_mib)});
    }
    out += format("**Mixed load** (issue 11): 64 clients, %d requests in %.1f s, each one of: status "
                  "35 %%, evaluate 20 %%, an uncached preview (random light, 128-512 px) 15 %%, list 10 %%, "
                  "a small upload (draft fit) then its DELETE 10 %%, plot or CSV table 10 %%; one "
                  "connection per client (keep-alive).\n\n",
                  static_cast<int>(all.size()) + all_failed, wall) +
           mixed.str() + "\n" +
           format("**CPU used by the mix** (utime + stime from /proc while the rounds ran, %.1f s "
                  "of wall): %s, this bench's clients %.1f s; the machine's %u cores were busy "
                  "%.1f of %.1f CPU-seconds (other processes: %.1f s). Per request: %.2f ms of "
                  "%s CPU.\n\n",
                  wall,
                  postgres ? format("replicas %.1f + %.1f s, PostgreSQL %.1f s", cpu_used.first,
                                    cpu_used.second, cpu_used.database).c_str()
                           : format("daemon %.1f s", cpu_used.first).c_str(),
                  cpu_used.bench, std::thread::hardware_concurrency(), cpu_used.busy, cpu_used.total,
                  cpu_used.busy - cpu_used.first - cpu_used.second - cpu_used.database - cpu_used.bench,
                  1e3 * (cpu_used.first + cpu_used.second + cpu_used.database) /
                      std::max<double>(1.0, static_cast<double>(all.size()) + all_failed),
                  postgres ? "replica and database" : "daemon") +
           "**Where the status and list time went** (the daemon's `Server-Timing` header of each "
           "answer: its handler's wall time and, of that, the wait for the job database; "
           "\"outside\" is the client's latency less the handler's, per request):\n\n" +
           where.str() + "\n" +
           format("Daemon memory (VmRSS): %.0f MiB before, %.0f MiB after, peak %.0f MiB (VmHWM, "
                  "since the daemon started: includes the fit-throughput scenario) / %.0f MiB "
                  "(sampled every 0.1 s during this scenario). After every %d requests: %s MiB.\n\n",
                  before.first, after.first, after.second, rss_peak_sampled, checkpoint, growth.c_str());
    if (memory_at.size() >= 2) {
      // Growth is judged from the first checkpoint (thread stacks, arenas and the model cache
      // are warm by then) and net of the render cache, which fills towards its budget over
      // the whole mix (about 30 KB a preview) and is bounded by --render-cache-bytes. The mix
      // also leaves every upload it cancelled while queued listed (a second DELETE would
      // remove it): a few KB per job, counted in "jobs listed".
      const MemoryPoint& first = memory_at.front();
      const MemoryPoint& last = memory_at.back();
      const double net = (last.rss - last.cache_mib) - (first.rss - first.cache_mib);
      const double per_thousand = net * 1000.0 / std::max(1, last.requests - first.requests);
      out += format("**Memory over the mix**, sampled between rounds of %d requests with no "
                    "request in flight (the 64 clients keep their connections; render cache "
                    "bytes and listed jobs from GET /metrics):\n\n",
                    checkpoint) +
             memory.str() + "\n" +
             format("From %d to %d requests: VmRSS %+.1f MiB, of which the render cache %+.1f "
                    "MiB (budget 64 MiB) and the rest %+.1f MiB (%+.0f jobs listed). Goal "
                    "(issue 13): no growth over 1,000 requests beyond the render cache "
                    "(rest <= 2 MiB per 1,000 requests; measured %.1f): **%s**.\n\n",
                    first.requests, last.requests, last.rss - first.rss,
                    last.cache_mib - first.cache_mib, net, last.jobs - first.jobs, per_thousand,
                    per_thousand <= 2.0 ? "met" : "MISSED");
    }
    if (all_failed > 0) {
      all_clean = false;
      out += "First error: " + first_failure + "\n\n";
    }
    if (postgres) {
      // Goals of issue 28 for two replicas on one database (kinds 0 and 3: status and list).
      const double status_p99 = 1e3 * percentile(kind_latency[0], 0.99);
      const double list_p99 = 1e3 * percentile(kind_latency[3], 0.99);
      out += format("Goal (issue 28): on two PostgreSQL replicas, status p99 <= 50 ms (measured "
                    "%.2f) and list p99 <= 100 ms (measured %.2f), no 5xx other than 503: **%s**.\n\n",
                    status_p99, list_p99,
                    status_p99 <= 50.0 && list_p99 <= 100.0 && all_failed == 0 ? "met" : "MISSED");
    }
  }
  // --- Many stored jobs (--postgres): a list page and a status read once the database holds
  // thousands of jobs, as a replica that has run for a while does. The mix above stores a few
  // hundred; the cost of a list page must not grow with the jobs stored.
  if (postgres) {
    const int stored_target = quick ? 500 : 5000;
    // Fits that fail at once (no sample above the horizon): the workers finish them in
    // microseconds, so the jobs pile up as finished ones without fitting load.
    const std::string horizon =
        "theta_i,phi_i,theta_o,phi_o,r,g,b\n90,0,90,180,0.5,0.5,0.5\n90,0,90,90,0.5,0.5,0.5\n";
    const double fill_start = now_seconds();
    std::atomic<int> posted{0}, fill_errors{0};
    std::mutex fill_mutex;
    std::string fill_first_error;
    std::vector<std::thread> fillers;
    for (int t = 0; t < 4; ++t) {
      fillers.emplace_back([&, t] {
        httplib::Client c("127.0.0.1", mix_ports[static_cast<std::size_t>(t) % mix_ports.size()]);
        c.set_read_timeout(30, 0);
        while (posted.fetch_add(1) < stored_target && now_seconds() - fill_start < 240.0) {
          for (;;) {
            const httplib::Result r = c.Post("/v1/fits?format=csv&quality=draft&name=stored", horizon, "text/csv");
            if (r && r->status == 503) {  // the queue of 64 is full: wait for the workers
              std::this_thread::sleep_for(std::chrono::milliseconds(50));
              continue;
            }
            // 200: the job finished before the answer was sent (as these do).
            if (!r || (r->status != 202 && r->status != 200)) {
              ++fill_errors;
              std::lock_guard<std::mutex> lock(fill_mutex);
              if (fill_first_error.empty()) {
                fill_first_error = r ? format("HTTP %d: %.200s", r->status, r->body.c_str())
                                     : "transport error " + httplib::to_string(r.error());
              }
            }
            break;
          }
        }
      });
    }
    for (std::thread& t : fillers) t.join();
    httplib::Client c("127.0.0.1", daemon.port);
    c.set_read_timeout(30, 0);
    const auto none_with = [&](const char* status) {
      const httplib::Result r = c.Get((std::string("/v1/fits?limit=1&status=") + status).c_str());
      return r && r->status == 200 && nlohmann::json::parse(r->body).at("fits").empty();
    };
    while (now_seconds() - fill_start < 300.0 && !(none_with("queued") && none_with("running"))) {
      std::this_thread::sleep_for(std::chrono::milliseconds(500));
    }
    const double fill_seconds = now_seconds() - fill_start;
    // Every page once: the number of jobs stored, and the id 2,000 jobs down the list (a cursor
    // deep in it; the last job when fewer are stored).
    std::string deep;
    std::size_t stored = 0;
    for (std::string next = "/v1/fits?limit=1000"; !next.empty();) {
      const httplib::Result r = c.Get(next.c_str());
      if (!r || r->status != 200) break;
      const nlohmann::json doc = nlohmann::json::parse(r->body);
      for (const auto& fit : doc.at("fits")) {
        if (++stored <= 2000) deep = fit.at("id").get<std::string>();
      }
      next = doc.contains("links") ? doc.at("links").at("next").get<std::string>() : "";
    }
    struct Read {
      std::string name, path;
      int total;
    };
    const std::vector<Read> reads{{"list `GET /v1/fits?limit=100`", "/v1/fits?limit=100", 500},
                                  {format("list, the page after job %zu", std::min<std::size_t>(stored, 2000)),
                                   "/v1/fits?limit=100&after=" + deep, 500},
                                  {"status `GET /v1/fits/{id}`", status_path, 2000}};
    MarkdownTable stored_reads({"request", "clients", "requests ok", "503", "errors", "req/s", "p50 ms", "p99 ms"});
    for (const Read& read : reads) {
      const LoadResult r = run_load(
          daemon.port, 8, quick ? 50 : read.total, 30.0,
          [&](httplib::Client& client) { return client.Get(read.path.c_str()); }, true);
      stored_reads.add_row({read.name, "8", std::to_string(r.ok), std::to_string(r.back_pressure),
                     std::to_string(r.errors), format("%.0f", r.ok / r.wall),
                     format("%.2f", 1e3 * percentile(r.latency, 0.5)),
                     format("%.2f", 1e3 * percentile(r.latency, 0.99))});
      if (r.errors > 0) all_clean = false;
    }
    if (fill_errors > 0) all_clean = false;
    out += format("**Many stored jobs:** %d more uploads that fail at once (no sample above the "
                  "horizon) were posted through both replicas and finished in %.1f s (%d errors), "
                  "so the database held %zu jobs; then, with no other request of the bench in flight, 8 clients read "
                  "from the first replica (one keep-alive connection each):\n\n",
                  stored_target, fill_seconds, fill_errors.load(), stored) +
           stored_reads.str() + "\n";
    if (!fill_first_error.empty()) out += "First error while storing them: " + fill_first_error + "\n\n";
  }
  // --- Hostile memory (issue 28): requests built to make the daemon hold memory ------------
  // Why not with --postgres: the responses held are the same whichever store keeps the jobs.
  if (!postgres) {
    MarkdownTable hostile({"case", "answer", "idle MiB", "peak MiB", "10 s after MiB", "goal"});
    bool hostile_met = true;
    auto add = [&](const std::string& name, const HostileMemory& m) {
      // Goal: at most 64 MiB above idle while it runs, back within 32 MiB of idle 10 s after.
      const bool met = m.peak - m.idle <= 64.0 && m.after - m.idle <= 32.0;
      hostile_met = hostile_met && met;
      hostile.add_row({name, m.answer.empty() ? "(closed)" : m.answer, format("%.0f", m.idle),
                       format("%.0f", m.peak), format("%.0f", m.after), met ? "met" : "MISSED"});
    };
    const std::string chunk = "100000\r\n" + std::string(0x100000, 'x') + "\r\n";
    add("chunked 200 MiB body on POST /livez (no token needed)", measure_hostile(daemon.pid, [&] {
          return push_until_refused(daemon.port,
                                    "POST /livez HTTP/1.1\r\nHost: h\r\nTransfer-Encoding: chunked\r\n\r\n",
                                    chunk, 200u << 20);
        }));
    add("a 200 MiB chunk-size line on POST /v1/fits", measure_hostile(daemon.pid, [&] {
          return push_until_refused(daemon.port,
                                    "POST /v1/fits HTTP/1.1\r\nHost: h\r\nContent-Type: text/csv\r\n"
                                    "Transfer-Encoding: chunked\r\n\r\n",
                                    std::string(1u << 20, '1'), 200u << 20);
        }));
    const std::size_t brackets = 60u << 20;
    add("a 60 MiB JSON body of '['", measure_hostile(daemon.pid, [&] {
          return push_until_refused(daemon.port,
                                    "POST /v1/fits HTTP/1.1\r\nHost: h\r\nContent-Type: application/json\r\n"
                                    "Content-Length: " + std::to_string(brackets) + "\r\n\r\n",
                                    std::string(1u << 20, '['), brackets);
        }));
    add("20 clients that do not read a MERL export", measure_hostile(daemon.pid, [&] {
          std::vector<int> fds;
          for (int i = 0; i < 20; ++i) {
            const int fd = connect_loopback(daemon.port);
            if (fd < 0) continue;
            int small = 4096;
            ::setsockopt(fd, SOL_SOCKET, SO_RCVBUF, &small, sizeof small);
            const std::string request = "GET /v1/fits/" + id + "/export?to=merl HTTP/1.1\r\nHost: h\r\n\r\n";
            if (::send(fd, request.data(), request.size(), MSG_NOSIGNAL) > 0) fds.push_back(fd);
          }
          std::this_thread::sleep_for(std::chrono::seconds(15));
          for (int fd : fds) ::close(fd);
          return std::string("(not read)");
        }));
    out += "**Hostile memory** (issue 28): the daemon's VmRSS while each request runs (sampled "
           "every 50 ms) and 10 s after it. Goal: at most 64 MiB above idle, back within 32 MiB "
           "of idle 10 s after.\n\n" +
           hostile.str() + "\n" + format("Hostile memory goal: **%s**.\n\n", hostile_met ? "met" : "MISSED");
  }

  out += format("Goal (issue 6): no errors other than the documented 503 back-pressure: %s.\n\n",
                goal_word(all_clean));
  stop_daemon(daemon);
  stop_daemon(second);
  write_text_file(fragment, out);
  std::printf("%s", out.c_str());
  return 0;
}
