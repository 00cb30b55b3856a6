#include "store/postgres_server.h"

#include <libpq-fe.h>
#include <pwd.h>
#include <signal.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <vector>

namespace brdfmap::testing {
namespace {

namespace fs = std::filesystem;

std::string find_bindir() {
  // An explicit folder is the only one tried: a wrong setting fails instead of falling back.
  std::vector<std::string> candidates;
  if (const char* env = std::getenv("BRDFMAP_PG_BINDIR")) {
    candidates.emplace_back(env);
  } else {
    candidates.emplace_back("/usr/lib/postgresql/15/bin");
  }
  for (const std::string& dir : candidates) {
    if (::access((dir + "/initdb").c_str(), X_OK) == 0 &&
        ::access((dir + "/pg_ctl").c_str(), X_OK) == 0 &&
        ::access((dir + "/postgres").c_str(), X_OK) == 0) {
      return dir;
    }
  }
  throw std::runtime_error("PostgreSQL server binaries (initdb, pg_ctl, postgres) not found in " +
                           candidates.front() +
                           ": install the Debian package postgresql-15 (.ci/install-deps --test)"
                           " or point BRDFMAP_PG_BINDIR at them");
}

std::string read_text(const std::string& path) {
  std::ifstream in(path);
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

}  // namespace

PostgresServer::PostgresServer() : bindir_(find_bindir()) {
  std::string pattern = (fs::temp_directory_path() / "brdfmap-pg-XXXXXX").string();
  if (::mkdtemp(pattern.data()) == nullptr) {
    throw std::runtime_error("cannot create a temporary folder for PostgreSQL: " + pattern);
  }
  dir_ = pattern;
  try {
    as_nobody_ = ::geteuid() == 0;
    if (as_nobody_) {
      const passwd* nobody = ::getpwnam("nobody");
      if (nobody == nullptr) throw std::runtime_error("no user 'nobody' to run PostgreSQL as");
      if (::chown(dir_.c_str(), nobody->pw_uid, nobody->pw_gid) != 0) {
        throw std::runtime_error("cannot give " + dir_ + " to the user nobody");
      }
    }
    // --no-sync and fsync=off: a test cluster need not survive a power cut, and both make
    // initdb and every commit much faster. A clean restart still keeps every committed row.
    run_as_owner(bindir_ + "/initdb -D " + dir_ +
                 "/data -U brdfmap -A trust -E UTF8 "
                 "--no-locale --no-sync");
    std::ofstream conf(dir_ + "/data/postgresql.conf", std::ios::app);
    conf << "\n# brdfmap test cluster: a unix socket in its own folder, no TCP\n"
         << "listen_addresses = ''\n"
         << "unix_socket_directories = '" << dir_ << "'\n"
         << "port = 5432\n"
         << "fsync = off\n"
         << "max_connections = 40\n";
    conf.close();
    if (!conf) throw std::runtime_error("cannot write " + dir_ + "/data/postgresql.conf");
    start();
  } catch (...) {
    std::error_code ignored;
    fs::remove_all(dir_, ignored);
    throw;
  }
}

PostgresServer::~PostgresServer() {
  thaw();
  if (running_) {
    try {
      stop();
    } catch (...) {
      // The server may already be gone; the folder is removed all the same.
    }
  }
  std::error_code ignored;
  fs::remove_all(dir_, ignored);
}

std::string PostgresServer::run_as_owner(const std::string& command) const {
  const std::string output = dir_ + "/command.log";
  // Run from the cluster folder: the unprivileged user may not enter the caller's directory.
  const std::string full = "cd " + dir_ + " && " + (as_nobody_ ? "runuser -u nobody -- " : "") +
                           command + " > " + output + " 2>&1";
  const int rc = std::system(full.c_str());
  const std::string text = read_text(output);
  if (rc != 0) {
    throw std::runtime_error("PostgreSQL test cluster: `" + command + "` failed:\n" + text +
                             "\nserver log:\n" + read_text(dir_ + "/server.log"));
  }
  return text;
}

void PostgresServer::start() {
  run_as_owner(bindir_ + "/pg_ctl -D " + dir_ + "/data -l " + dir_ + "/server.log -w -t 60 start");
  running_ = true;
}

void PostgresServer::stop() {
  running_ = false;
  run_as_owner(bindir_ + "/pg_ctl -D " + dir_ + "/data -m fast -w -t 60 stop");
}

void PostgresServer::freeze() {
  std::ifstream pid_file(dir_ + "/data/postmaster.pid");
  int postmaster = 0;
  if (!(pid_file >> postmaster) || postmaster <= 0) {
    throw std::runtime_error("PostgreSQL test cluster: no postmaster.pid to freeze");
  }
  std::vector<int> pids = {postmaster};
  for (const auto& entry : fs::directory_iterator("/proc")) {
    const std::string name = entry.path().filename().string();
    if (name.find_first_not_of("0123456789") != std::string::npos) continue;
    std::ifstream stat(entry.path() / "stat");
    std::string line;
    if (!std::getline(stat, line)) continue;
    // pid (comm) state ppid ...: comm may hold spaces, so read after the last ')'.
    const std::size_t close = line.rfind(')');
    if (close == std::string::npos) continue;
    std::istringstream rest(line.substr(close + 1));
    std::string state;
    int ppid = 0;
    rest >> state >> ppid;
    if (ppid == postmaster) pids.push_back(std::stoi(name));
  }
  for (int pid : pids) {
    if (::kill(pid, SIGSTOP) == 0) frozen_.push_back(pid);
  }
}

void PostgresServer::thaw() {
  for (int pid : frozen_) ::kill(pid, SIGCONT);
  frozen_.clear();
}

void PostgresServer::restart() {
  stop();
  start();
}

std::string PostgresServer::conninfo(const std::string& database) const {
  return "host=" + dir_ + " port=5432 user=brdfmap dbname=" + database;
}

void PostgresServer::create_database(const std::string& name) const {
  for (char ch : name) {
    if (!((ch >= 'a' && ch <= 'z') || (ch >= '0' && ch <= '9') || ch == '_')) {
      throw std::invalid_argument("test database name must be [a-z0-9_]: " + name);
    }
  }
  PGconn* conn = PQconnectdb(conninfo().c_str());
  std::string error;
  if (PQstatus(conn) != CONNECTION_OK) {
    error = PQerrorMessage(conn);
  } else {
    // An identifier cannot be a statement parameter; the name was checked above.
    PGresult* res = PQexec(conn, ("CREATE DATABASE " + name).c_str());
    if (PQresultStatus(res) != PGRES_COMMAND_OK) error = PQresultErrorMessage(res);
    PQclear(res);
  }
  PQfinish(conn);
  if (!error.empty())
    throw std::runtime_error("cannot create test database " + name + ": " + error);
}

}  // namespace brdfmap::testing
