#include "daemon/server_config.h"

#include <algorithm>
#include <cerrno>
#include <cstdlib>
#include <fstream>
#include <functional>
#include <sstream>
#include <thread>

extern char** environ;

namespace brdfmap::service {
namespace {

/// One setting: its flag (without "--"), environment variable, value name, help and how a
/// text value is stored into the config.
struct Setting {
  const char* flag;
  const char* env;
  const char* value_name;
  const char* help;
  std::function<void(ServerConfig&, const std::string& text, const std::string& where)> apply;
};

long long parse_integer(const std::string& text, const std::string& where, long long lo,
                        long long hi) {
  errno = 0;
  char* end = nullptr;
  const long long value = std::strtoll(text.c_str(), &end, 10);
  if (text.empty() || end != text.c_str() + text.size() || errno == ERANGE || value < lo ||
      value > hi) {
    throw ConfigError(where + " expects an integer in [" + std::to_string(lo) + ", " +
                      std::to_string(hi) + "], got '" + text + "'");
  }
  return value;
}

const std::vector<Setting>& settings() {
  static const std::vector<Setting> list = {
      {"host", "BRDFMAP_HOST", "ADDR", "address to bind (default 127.0.0.1; expose through a reverse proxy)",
       [](ServerConfig& c, const std::string& t, const std::string& w) {
         if (t.empty()) throw ConfigError(w + " expects an address, got an empty value");
         c.host = t;
       }},
      {"port", "BRDFMAP_PORT", "PORT", "TCP port (default 8080; 0 = any free port)",
       [](ServerConfig& c, const std::string& t, const std::string& w) {
         c.port = static_cast<int>(parse_integer(t, w, 0, 65535));
       }},
      {"data-dir", "BRDFMAP_DATA_DIR", "DIR", "job store directory (default ./var)",
       [](ServerConfig& c, const std::string& t, const std::string& w) {
         if (t.empty()) throw ConfigError(w + " expects a directory, got an empty value");
         c.data_dir = t;
       }},
      {"workers", "BRDFMAP_WORKERS", "N",
       "fit worker threads (default: number of cores; 0 = store jobs without running them)",
       [](ServerConfig& c, const std::string& t, const std::string& w) {
         c.workers = static_cast<int>(parse_integer(t, w, 0, 256));
         c.workers_given = true;
       }},
      {"queue-size", "BRDFMAP_QUEUE_SIZE", "N",
       "queued fits before POST /v1/fits answers 503 (default 64)",
       [](ServerConfig& c, const std::string& t, const std::string& w) {
         c.queue_size = static_cast<int>(parse_integer(t, w, 0, 100000));
       }},
      {"token-file", "BRDFMAP_TOKEN_FILE", "FILE",
       "require 'Authorization: Bearer TOKEN' with the token read from FILE (or set BRDFMAP_TOKEN)",
       [](ServerConfig& c, const std::string& t, const std::string& w) {
         if (t.empty()) throw ConfigError(w + " expects a file name, got an empty value");
         c.token_file = t;
       }},
      {"max-upload-bytes", "BRDFMAP_MAX_UPLOAD_BYTES", "BYTES",
       "largest request body (default 67108864; a MERL file is 34992012)",
       [](ServerConfig& c, const std::string& t, const std::string& w) {
         c.max_upload_bytes =
             static_cast<std::size_t>(parse_integer(t, w, 1024, 4LL * 1024 * 1024 * 1024));
       }},
      {"max-preview-px", "BRDFMAP_MAX_PREVIEW_PX", "PX",
       "largest preview or plot edge in pixels (default 1024)",
       [](ServerConfig& c, const std::string& t, const std::string& w) {
         c.max_preview_px = static_cast<int>(parse_integer(t, w, 8, 8192));
       }},
      {"max-components", "BRDFMAP_MAX_COMPONENTS", "N",
       "largest M and N a fit may ask for (default 64)",
       [](ServerConfig& c, const std::string& t, const std::string& w) {
         c.max_components = static_cast<int>(parse_integer(t, w, 1, 1024));
       }},
      {"max-lights", "BRDFMAP_MAX_LIGHTS", "N", "most lights in one preview (default 16)",
       [](ServerConfig& c, const std::string& t, const std::string& w) {
         c.max_lights = static_cast<int>(parse_integer(t, w, 1, 1024));
       }},
      {"request-timeout", "BRDFMAP_REQUEST_TIMEOUT", "SECONDS",
       "socket read/write timeout, and the deadline of a whole request head (default 30)",
       [](ServerConfig& c, const std::string& t, const std::string& w) {
         c.request_timeout_s = static_cast<int>(parse_integer(t, w, 1, 3600));
       }},
      {"body-timeout", "BRDFMAP_BODY_TIMEOUT", "SECONDS",
       "a request body must arrive within this after its head (default 120)",
       [](ServerConfig& c, const std::string& t, const std::string& w) {
         c.body_timeout_s = static_cast<int>(parse_integer(t, w, 1, 86400));
       }},
      {"drain-grace", "BRDFMAP_DRAIN_GRACE", "SECONDS",
       "after SIGTERM, requests in flight are cut after this (default 10)",
       [](ServerConfig& c, const std::string& t, const std::string& w) {
         c.drain_grace_s = static_cast<int>(parse_integer(t, w, 0, 600));
       }},
      {"http-threads", "BRDFMAP_HTTP_THREADS", "N",
       "connection threads; each open connection holds one (default 64)",
       [](ServerConfig& c, const std::string& t, const std::string& w) {
         c.http_threads = static_cast<int>(parse_integer(t, w, 2, 1024));
       }},
      {"render-slots", "BRDFMAP_RENDER_SLOTS", "N",
       "previews, plots and reconstructed tables computed at once; others wait for a slot "
       "(default 0 = the number of cores)",
       [](ServerConfig& c, const std::string& t, const std::string& w) {
         c.render_slots = static_cast<int>(parse_integer(t, w, 0, 256));
       }},
      {"render-wait", "BRDFMAP_RENDER_WAIT", "SECONDS",
       "how long a render waits for a slot before it is answered 503 (default 30)",
       [](ServerConfig& c, const std::string& t, const std::string& w) {
         c.render_wait_s = static_cast<int>(parse_integer(t, w, 1, 3600));
       }},
      {"render-cache-bytes", "BRDFMAP_RENDER_CACHE_BYTES", "BYTES",
       "memory for cached previews and plots (default 67108864; 0 = no cache)",
       [](ServerConfig& c, const std::string& t, const std::string& w) {
         c.render_cache_bytes =
             static_cast<std::size_t>(parse_integer(t, w, 0, 64LL * 1024 * 1024 * 1024));
       }},
      {"store", "BRDFMAP_STORE", "KIND",
       "embedded (default: the data directory) or postgres (a database shared by replicas; "
       "its URL from BRDFMAP_DATABASE_URL or --database-url-file)",
       [](ServerConfig& c, const std::string& t, const std::string& w) {
         if (t != "embedded" && t != "postgres") {
           throw ConfigError(w + " expects embedded|postgres, got '" + t + "'");
         }
         c.store = t;
       }},
      {"database-url-file", "BRDFMAP_DATABASE_URL_FILE", "FILE",
       "--store postgres: read the libpq connection string or URI from FILE (or set "
       "BRDFMAP_DATABASE_URL)",
       [](ServerConfig& c, const std::string& t, const std::string& w) {
         if (t.empty()) throw ConfigError(w + " expects a file name, got an empty value");
         c.database_url_file = t;
       }},
      {"replica-id", "BRDFMAP_REPLICA_ID", "ID",
       "--store postgres: this replica's name in the job leases (default HOSTNAME-PID)",
       [](ServerConfig& c, const std::string& t, const std::string& w) {
         const bool printable = !t.empty() && t.size() <= 128 &&
                                std::all_of(t.begin(), t.end(),
                                            [](char ch) { return ch > 0x20 && ch < 0x7f; });
         if (!printable) throw ConfigError(w + " expects 1-128 printable ASCII characters");
         c.replica_id = t;
       }},
      {"lease-seconds", "BRDFMAP_LEASE_SECONDS", "SECONDS",
       "--store postgres: a running fit's lease; another replica takes the fit over when its "
       "replica has not renewed it for this long (default 30)",
       [](ServerConfig& c, const std::string& t, const std::string& w) {
         c.lease_seconds = static_cast<int>(parse_integer(t, w, 1, 3600));
       }},
      {"poll-interval-ms", "BRDFMAP_POLL_INTERVAL_MS", "MS",
       "--store postgres: how often idle workers look for queued fits (default 500)",
       [](ServerConfig& c, const std::string& t, const std::string& w) {
         c.poll_interval_ms = static_cast<int>(parse_integer(t, w, 10, 60000));
       }},
      {"log-level", "BRDFMAP_LOG_LEVEL", "LEVEL",
       "trace, debug, info, warn, error or off (default info)",
       [](ServerConfig& c, const std::string& t, const std::string& w) {
         static const char* levels[] = {"trace", "debug", "info", "warn", "error", "off"};
         if (std::find(std::begin(levels), std::end(levels), t) == std::end(levels)) {
           throw ConfigError(w + " expects trace|debug|info|warn|error|off, got '" + t + "'");
         }
         c.log_level = t;
       }},
  };
  return list;
}

std::string read_token_file(const std::string& path, const std::string& flag = "--token-file") {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw ConfigError(flag + ": cannot read '" + path + "'");
  std::ostringstream text;
  text << in.rdbuf();
  std::string token = text.str();
  // Why: files written by `echo` end with a newline that is not part of the token.
  while (!token.empty() && (token.back() == '\n' || token.back() == '\r')) token.pop_back();
  return token;
}

void check_token(const std::string& token, const std::string& where) {
  // Why: the token travels in a header; control characters or spaces would make it
  // impossible to send and hint at a broken file.
  if (token.empty()) throw ConfigError(where + ": the token is empty");
  for (unsigned char ch : token) {
    if (ch <= 0x20 || ch >= 0x7f) {
      throw ConfigError(where + ": the token must be printable ASCII without spaces");
    }
  }
}

}  // namespace

ServerConfig parse_server_config(const std::vector<std::string>& args,
                                 const std::map<std::string, std::string>& env, bool* help) {
  ServerConfig config;
  if (help) *help = false;
  for (const auto& s : settings()) {
    const auto it = env.find(s.env);
    if (it != env.end()) s.apply(config, it->second, std::string("environment variable ") + s.env);
  }
  std::map<std::string, bool> seen;
  for (std::size_t i = 0; i < args.size(); ++i) {
    const std::string& arg = args[i];
    if (arg == "--help" || arg == "-h") {
      if (help) *help = true;
      continue;
    }
    if (arg.size() < 3 || arg.compare(0, 2, "--") != 0) {
      throw ConfigError("unexpected argument '" + arg + "' (brdfmapd takes only options; see --help)");
    }
    std::string name = arg.substr(2);
    std::string value;
    bool inline_value = false;
    if (const auto eq = name.find('='); eq != std::string::npos) {
      value = name.substr(eq + 1);
      name.resize(eq);
      inline_value = true;
    }
    const Setting* setting = nullptr;
    for (const auto& s : settings()) {
      if (name == s.flag) setting = &s;
    }
    if (!setting) throw ConfigError("unknown option --" + name + " (see --help)");
    if (seen[name]) throw ConfigError("option --" + name + " given more than once");
    seen[name] = true;
    if (!inline_value) {
      if (i + 1 >= args.size()) {
        throw ConfigError("option --" + name + " needs a value " + setting->value_name);
      }
      value = args[++i];
    }
    setting->apply(config, value, "option --" + name);
  }
  if (!config.workers_given) {
    config.workers = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  }
  if (config.render_slots == 0) {
    config.render_slots = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  }
  if (!config.token_file.empty()) {
    config.token = read_token_file(config.token_file);
    check_token(config.token, "--token-file " + config.token_file);
  } else if (const auto it = env.find("BRDFMAP_TOKEN"); it != env.end()) {
    config.token = it->second;
    check_token(config.token, "environment variable BRDFMAP_TOKEN");
  }
  if (config.store == "postgres") {
    if (!config.database_url_file.empty()) {
      config.database_url = read_token_file(config.database_url_file, "--database-url-file");
      if (config.database_url.empty()) {
        throw ConfigError("--database-url-file " + config.database_url_file + ": the file is empty");
      }
    } else if (const auto it = env.find("BRDFMAP_DATABASE_URL"); it != env.end() && !it->second.empty()) {
      config.database_url = it->second;
    } else {
      throw ConfigError(
          "--store postgres needs the database's connection string: set BRDFMAP_DATABASE_URL "
          "or give --database-url-file FILE");
    }
  } else {
    // Why refused: with the embedded store these settings would do nothing, which hides a typo
    // in --store (BRDFMAP_DATABASE_URL alone is allowed: an environment may be shared).
    for (const char* flag : {"database-url-file", "replica-id", "lease-seconds", "poll-interval-ms"}) {
      const bool from_env = [&] {
        for (const auto& s : settings()) {
          if (flag == std::string(s.flag)) return env.count(s.env) > 0;
        }
        return false;
      }();
      if (seen[flag] || from_env) {
        throw ConfigError(std::string("--") + flag + " applies to --store postgres only");
      }
    }
  }
  return config;
}

std::string server_help_text() {
  std::ostringstream out;
  out << "usage: brdfmapd [OPTIONS]\n\n"
         "The brdfmap HTTP fitting service (API: api/openapi.yaml). Every option can also be\n"
         "set by the environment variable shown; the command line wins. BRDFMAP_TOKEN holds\n"
         "the bearer token itself (prefer --token-file: the environment is visible to other\n"
         "processes of the same user).\n\noptions:\n";
  for (const auto& s : settings()) {
    std::string left = std::string("  --") + s.flag + " " + s.value_name;
    left.resize(std::max<std::size_t>(left.size() + 2, 30), ' ');
    out << left << s.help << "\n" << std::string(30, ' ') << "[" << s.env << "]\n";
  }
  out << "  --help                      show this help\n\n"
         "exit codes: 0 stopped by SIGTERM/SIGINT, 1 runtime failure (bind, data directory),\n"
         "2 bad command line or environment\n";
  return out.str();
}

std::map<std::string, std::string> process_environment() {
  std::map<std::string, std::string> env;
  for (char** entry = environ; entry && *entry; ++entry) {
    const std::string text = *entry;
    const auto eq = text.find('=');
    if (eq != std::string::npos) env[text.substr(0, eq)] = text.substr(eq + 1);
  }
  return env;
}

}  // namespace brdfmap::service
