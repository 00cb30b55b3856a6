// PostgresServer: a throw-away PostgreSQL cluster for one test process. initdb + pg_ctl start
// into a fresh temporary folder, listening on a unix socket in that folder only (no TCP port
// to collide with other tests or a system service); stopped and removed by the destructor.
//
// PostgreSQL refuses to run as root, so when the tests run as root the cluster is created and
// run as the unprivileged user `nobody` (runuser), which owns the folder.
//
// The server binaries are looked up in $BRDFMAP_PG_BINDIR when set, else in Debian's
// /usr/lib/postgresql/15/bin; when they are missing the constructor throws, naming the Debian
// package: these tests fail rather than skip, so a machine without PostgreSQL cannot pass them.
#pragma once

#include <string>
#include <vector>

namespace brdfmap::testing {

class PostgresServer {
 public:
  PostgresServer();   ///< initdb + start; throws std::runtime_error with the server's log
  ~PostgresServer();  ///< stop + remove the folder
  PostgresServer(const PostgresServer&) = delete;
  PostgresServer& operator=(const PostgresServer&) = delete;

  /// A libpq connection string for `database` as the cluster's superuser.
  std::string conninfo(const std::string& database = "postgres") const;
  /// CREATE DATABASE `name` (lowercase letters, digits and '_').
  void create_database(const std::string& name) const;
  /// Stops the server (connections are cut) and starts it again on the same data.
  void restart();
  /// Stops the server; start() brings it back.
  void stop();
  void start();
  /// SIGSTOP of the postmaster and every process it started: the server keeps its sockets but
  /// answers nothing (a frozen database, as under a hung host). thaw() sends SIGCONT; the
  /// destructor thaws a frozen server before it stops it.
  void freeze();
  void thaw();

 private:
  std::string run_as_owner(const std::string& command) const;  ///< throws with the output
  std::string bindir_;
  std::string dir_;
  bool as_nobody_ = false;
  bool running_ = false;
  std::vector<int> frozen_;  ///< pids stopped by freeze()
};

}  // namespace brdfmap::testing
