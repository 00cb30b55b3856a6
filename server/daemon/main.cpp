// brdfmapd: the brdfmap HTTP fitting service. Everything lives in brdfmap_service; this file
// parses the configuration, binds, and turns SIGTERM / SIGINT into a graceful stop.
#include <netinet/in.h>
#include <netinet/tcp.h>
#include <pthread.h>
#include <malloc.h>
#include <signal.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <condition_variable>
#include <cstdio>
#include <cstring>
#include <iostream>
#include <mutex>
#include <optional>
#include <thread>

#include <httplib.h>
#include <spdlog/sinks/stdout_sinks.h>
#include <spdlog/spdlog.h>

#include "daemon/http/thread_slice.h"
#include "daemon/store/data_dir_lock.h"
#include "daemon/jobs/replica_job_manager.h"
#include "daemon/server_config.h"
#include "daemon/service.h"

namespace {

/// The replica's name when none is given: HOSTNAME-PID (unique among live replicas; a
/// restarted replica is a new owner, so it never mistakes a dead one's lease for its own).
std::string default_replica_id() {
  char host[256] = {0};
  if (gethostname(host, sizeof host - 1) != 0 || host[0] == '\0') std::strcpy(host, "brdfmapd");
  return std::string(host) + "-" + std::to_string(getpid());
}

}  // namespace

int main(int argc, char** argv) {
  using namespace brdfmap::service;
  ServerConfig config;
  try {
    bool help = false, version = false;
    config = parse_server_config(std::vector<std::string>(argv + 1, argv + argc),
                                 process_environment(), &help, &version);
    if (version) {
      std::cout << server_version_text();
      return 0;
    }
    if (help) {
      std::cout << server_help_text();
      return 0;
    }
  } catch (const ConfigError& e) {
    std::cerr << "brdfmapd: " << e.what() << "\n";
    return 2;
  }

  // glibc's allocator gives every thread that allocates concurrently an arena of its own (up
  // to 8 per core) and raises its mmap threshold after large frees, so the image and table
  // buffers of previews stay in fragmented arenas. Under a 64-client mix (bench_service) that
  // held 410 MiB after the load; with 4 arenas and large blocks always mapped (and returned on
  // free) 205 MiB, without growth over 6,000 requests. The threshold is 4 MiB rather than 1:
  // the 3 MiB float image of a 512² preview then comes from the arenas and is reused by the
  // next render instead of being mapped, faulted in and unmapped per request (with the render
  // slots' trim past 16 MiB of free heap, heap_release.h: the daemon's CPU per uncached 512²
  // preview 24.2 -> 22.2 ms; the mix's RSS unchanged, 201 MiB after 6,000 requests).
  mallopt(M_ARENA_MAX, 4);
  mallopt(M_MMAP_THRESHOLD, 4 << 20);

  auto logger = spdlog::stderr_logger_mt("brdfmapd");
  logger->set_pattern("%Y-%m-%dT%H:%M:%S.%e %l %v");
  logger->set_level(spdlog::level::from_str(config.log_level));
  logger->flush_on(spdlog::level::info);

  // Block the stop signals in every thread; one thread waits for them with sigwait.
  sigset_t stop_signals;
  sigemptyset(&stop_signals);
  sigaddset(&stop_signals, SIGTERM);
  sigaddset(&stop_signals, SIGINT);
  pthread_sigmask(SIG_BLOCK, &stop_signals, nullptr);
  // Why: a client that disconnects mid-response must not kill the process.
  signal(SIGPIPE, SIG_IGN);

  try {
    // Why first: two daemons on one data directory would both run every queued fit. Replicas
    // of the PostgreSQL store share their work through leases instead and keep no data
    // directory.
    std::optional<DataDirLock> data_dir_lock;
    JobQueueFactory make_queue;
    if (config.store == "postgres") {
      if (config.replica_id.empty()) config.replica_id = default_replica_id();
      make_queue = [&config, logger](FitRunner runner, FinishObserver on_finished,
                                     StoreErrorLog on_store_error) -> std::unique_ptr<JobQueue> {
        ReplicaJobManager::Options options;
        options.conninfo = config.database_url;
        options.replica_id = config.replica_id;
        options.workers = config.workers;
        options.queue_size = config.queue_size;
        options.lease_seconds = config.lease_seconds;
        options.poll_interval = std::chrono::milliseconds(config.poll_interval_ms);
        // Threads for /livez, /metrics and the requests that need no database stay free even
        // when the database hangs (every waiting request holds a thread for up to 1 s).
        options.max_waiting_requests = std::max(1, config.http_threads - options.read_connections - 4);
        try {
          return std::make_unique<ReplicaJobManager>(
              options, std::move(runner), std::move(on_finished), std::move(on_store_error),
              [logger](const std::string& message) { logger->info("job store: {}", message); });
        } catch (const PostgresError& e) {
          throw std::runtime_error(std::string("--store postgres: cannot open the job database "
                                               "(BRDFMAP_DATABASE_URL / --database-url-file): ") +
                                   e.what());
        }
      };
    } else {
      data_dir_lock.emplace(config.data_dir);
    }
    Service service(config, logger, make_queue);
    httplib::Server server;
    service.setup(server);
    // Why not httplib::default_socket_options: it sets SO_REUSEPORT, with which a second
    // daemon binds a port already in use and the traffic splits between the two. SO_REUSEADDR
    // alone still allows a restart while old connections are in TIME_WAIT, but (on Linux) not
    // a second listener. TCP_NODELAY: without it a keep-alive response waits for the delayed
    // ACK of the previous one (~40 ms a request); accepted sockets inherit it on Linux.
    //
    // cpp-httplib 0.11.4 listens with a backlog of 5, compiled into Debian's library, so a
    // burst of a few dozen clients overflows the accept queue and the kernel drops their SYNs
    // (they retry after a second). Remember the listening socket and listen again on it with a
    // deeper queue once it is bound; Linux applies the new backlog to the same socket.
    socket_t listen_socket = -1;
    server.set_socket_options([&listen_socket](socket_t sock) {
      int yes = 1;
      setsockopt(sock, SOL_SOCKET, SO_REUSEADDR, &yes, sizeof yes);
      setsockopt(sock, IPPROTO_TCP, TCP_NODELAY, &yes, sizeof yes);
      listen_socket = sock;
    });
    int port = config.port;
    errno = 0;
    if (port == 0) {
      port = server.bind_to_any_port(config.host);
      if (port <= 0) throw std::runtime_error("cannot bind " + config.host + " on any port");
    } else if (!server.bind_to_port(config.host, port)) {
      const int err = errno;
      if (err == EADDRINUSE) {
        throw std::runtime_error("port " + std::to_string(port) + " on " + config.host +
                                 " is already in use (another brdfmapd?); choose --port");
      }
      throw std::runtime_error("cannot bind " + config.host + ":" + std::to_string(port) +
                               (err ? std::string(": ") + std::strerror(err) : std::string()));
    }
    constexpr int kListenBacklog = 1024;
    if (listen_socket >= 0 && ::listen(listen_socket, kListenBacklog) != 0) {
      logger->warn("could not deepen the listen queue to {}", kListenBacklog);
    }
    service.watch_connections(port);
    service.start();
    if (config.store == "postgres") {
      logger->info("listening on http://{}:{} (postgres store, replica {}, lease {} s, token {})",
                   config.host, port, config.replica_id, config.lease_seconds,
                   config.token.empty() ? "off" : "on");
    } else {
      logger->info("listening on http://{}:{} (data dir {}, token {})", config.host, port,
                   config.data_dir, config.token.empty() ? "off" : "on");
    }
    // The tests and scripts read this line to learn the port.
    std::printf("brdfmapd listening on http://%s:%d\n", config.host.c_str(), port);
    std::fflush(stdout);

    std::mutex done_mutex;
    std::condition_variable done_cv;
    bool done = false;
    std::thread signal_thread([&] {
      int received = 0;
      sigwait(&stop_signals, &received);
      logger->info("signal {}: stopping (requests in flight get {} s, queued fits are kept)",
                   received, config.drain_grace_s);
      service.begin_shutdown();
      server.stop();
      // The exit bound: connections are cut after the drain grace (ConnectionGuard); should
      // anything still hold the process 5 s later, it ends here. Jobs left running are
      // queued again at the next start, as after a crash.
      std::unique_lock<std::mutex> lock(done_mutex);
      const auto bound = std::chrono::seconds(config.drain_grace_s + 5);
      if (!done_cv.wait_for(lock, bound, [&] { return done; })) {
        logger->error("still running {} s after the signal: exiting now",
                      config.drain_grace_s + 5);
        _exit(1);
      }
    });
    // The accepting thread (this one) only hands new connections to the connection threads:
    // on their short slice it does so before a render, a fit or another program's slice ends
    // (a client polling with a new connection per request waits for it first).
    (void)request_time_slice(kConnectionThreadSlice);
    const bool listened = server.listen_after_bind();
    if (!listened) logger->error("the listening socket failed");
    service.stop();
    {
      std::lock_guard<std::mutex> lock(done_mutex);
      done = true;
    }
    done_cv.notify_all();
    // Why: listen_after_bind can also return without a signal (socket error); wake the
    // signal thread so it can be joined.
    pthread_kill(signal_thread.native_handle(), SIGTERM);
    signal_thread.join();
    logger->info("stopped");
    return listened ? 0 : 1;
  } catch (const std::exception& e) {
    logger->error("{}", e.what());
    return 1;
  }
}
