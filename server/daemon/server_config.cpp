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

long long parse_integer(const std::string& text, long long lo, long long hi, bool* ok) {
  errno = 0;
  char* end = nullptr;
  const long long value = std::strtoll(text.c_str(), &end, 10);
  *ok = !text.empty() && end == text.c_str() + text.size() && errno != ERANGE && value >= lo && value <= hi;
  return value;
}

/// An integer setting of `field` (int or std::size_t) accepting [lo, hi].
template <class Field>
ServerSetting integer_setting(const char* flag, const char* env, const char* value_name, const char* help,
                              Field ServerConfig::*field, long long lo, long long hi) {
  ServerSetting s;
  s.flag = flag;
  s.env = env;
  s.value_name = value_name;
  s.help = help;
  s.integer = true;
  s.minimum = lo;
  s.maximum = hi;
  s.store_value = [field](ServerConfig& c, const std::string& t) {
    c.*field = static_cast<Field>(std::strtoll(t.c_str(), nullptr, 10));
  };
  s.text = [field](const ServerConfig& c) { return std::to_string(c.*field); };
  return s;
}

/// A text setting of `field`: any non-empty text described by `value_words`, or one of `choices`.
ServerSetting text_setting(const char* flag, const char* env, const char* value_name, const char* help,
                           std::string ServerConfig::*field, const char* value_words,
                           std::vector<std::string> choices = {}) {
  ServerSetting s;
  s.flag = flag;
  s.env = env;
  s.value_name = value_name;
  s.help = help;
  s.value_words = value_words;
  s.choices = std::move(choices);
  s.store_value = [field](ServerConfig& c, const std::string& t) { c.*field = t; };
  s.text = [field](const ServerConfig& c) { return c.*field; };
  return s;
}

std::vector<ServerSetting> make_settings() {
  std::vector<ServerSetting> list;
  list.push_back(text_setting("host", "BRDFMAP_HOST", "ADDR", "address to bind (expose it through a reverse proxy)",
                              &ServerConfig::host, "an address"));
  list.push_back(integer_setting("port", "BRDFMAP_PORT", "PORT",
                                 "TCP port; 0 = any free port (printed on stdout: brdfmapd listening on "
                                 "http://HOST:PORT)",
                                 &ServerConfig::port, 0, 65535));
  list.push_back(text_setting("data-dir", "BRDFMAP_DATA_DIR", "DIR", "job store (created when missing)",
                              &ServerConfig::data_dir, "a directory"));
  ServerSetting workers = integer_setting("workers", "BRDFMAP_WORKERS", "N",
                                          "fit worker threads; 0 stores jobs without running them (maintenance)",
                                          &ServerConfig::workers, 0, 256);
  workers.default_words = "the number of cores";
  workers.store_value = [](ServerConfig& c, const std::string& t) {
    c.workers = static_cast<int>(std::strtoll(t.c_str(), nullptr, 10));
    c.workers_given = true;
  };
  list.push_back(std::move(workers));
  list.push_back(integer_setting("queue-size", "BRDFMAP_QUEUE_SIZE", "N",
                                 "fits waiting for a worker before POST /v1/fits answers 503",
                                 &ServerConfig::queue_size, 0, 100000));
  list.push_back(text_setting("token-file", "BRDFMAP_TOKEN_FILE", "FILE",
                              "require 'Authorization: Bearer TOKEN' (the token is FILE's first line; "
                              "BRDFMAP_TOKEN holds the token itself)",
                              &ServerConfig::token_file, "a file name"));
  list.push_back(integer_setting("max-upload-bytes", "BRDFMAP_MAX_UPLOAD_BYTES", "BYTES",
                                 "largest request body (a MERL file is 34992012 bytes)",
                                 &ServerConfig::max_upload_bytes, 1024, 4LL * 1024 * 1024 * 1024));
  list.push_back(integer_setting("max-preview-px", "BRDFMAP_MAX_PREVIEW_PX", "PX",
                                 "largest preview size or plot panel width in pixels", &ServerConfig::max_preview_px,
                                 8, 8192));
  list.push_back(integer_setting("max-components", "BRDFMAP_MAX_COMPONENTS", "N",
                                 "largest M and N a fit may ask for (also those of its quality preset)",
                                 &ServerConfig::max_components, 1, 1024));
  list.push_back(integer_setting("max-lights", "BRDFMAP_MAX_LIGHTS", "N", "most light parameters in one preview",
                                 &ServerConfig::max_lights, 1, 1024));
  list.push_back(integer_setting("request-timeout", "BRDFMAP_REQUEST_TIMEOUT", "SECONDS",
                                 "socket read and write timeout; also the deadline for a whole request head (and "
                                 "the keep-alive idle time)",
                                 &ServerConfig::request_timeout_s, 1, 3600));
  list.push_back(integer_setting("body-timeout", "BRDFMAP_BODY_TIMEOUT", "SECONDS",
                                 "a request body must have arrived this long after its head",
                                 &ServerConfig::body_timeout_s, 1, 86400));
  list.push_back(integer_setting("drain-grace", "BRDFMAP_DRAIN_GRACE", "SECONDS",
                                 "after SIGTERM / SIGINT, requests in flight are cut after this",
                                 &ServerConfig::drain_grace_s, 0, 600));
  list.push_back(integer_setting("http-threads", "BRDFMAP_HTTP_THREADS", "N",
                                 "connection threads (each open connection holds one)", &ServerConfig::http_threads, 2,
                                 1024));
  ServerSetting slots = integer_setting("render-slots", "BRDFMAP_RENDER_SLOTS", "N",
                                        "previews, plots and reconstructed tables computed at once, and as many "
                                        "uploads parsed at once (slots of their own); the others wait "
                                        "for a slot, so memory and the latency of cheap requests do not grow with "
                                        "the number of clients",
                                        &ServerConfig::render_slots, 0, 256);
  slots.default_words = "0 = the number of cores";
  list.push_back(std::move(slots));
  list.push_back(integer_setting("render-wait", "BRDFMAP_RENDER_WAIT", "SECONDS",
                                 "how long a render, or an upload's parse, waits for a slot before it is "
                                 "answered 503 with Retry-After (0 = refused at once when every slot is "
                                 "busy, for replicas behind a balancer that retries another one)",
                                 &ServerConfig::render_wait_s, 0, 3600));
  list.push_back(integer_setting("render-nice", "BRDFMAP_RENDER_NICE", "N",
                                 "nice value of the threads that compute previews, plots, tables and exports "
                                 "and parse uploads (0 = the connection threads' priority, 19 = the lowest; fits run at 10), so "
                                 "status reads and lists are answered first while they compute",
                                 &ServerConfig::render_nice, 0, 19));
  list.push_back(integer_setting("render-cache-bytes", "BRDFMAP_RENDER_CACHE_BYTES", "BYTES",
                                 "memory for cached previews, plots and tables; 0 = no cache",
                                 &ServerConfig::render_cache_bytes, 0, 64LL * 1024 * 1024 * 1024));
  list.push_back(text_setting("log-level", "BRDFMAP_LOG_LEVEL", "LEVEL", "the least severe log lines written",
                              &ServerConfig::log_level, "", {"trace", "debug", "info", "warn", "error", "off"}));
  list.push_back(text_setting("store", "BRDFMAP_STORE", "KIND",
                              "where jobs live: embedded (in --data-dir) or postgres (a PostgreSQL database "
                              "shared by replicas, docs/scale-out.md)",
                              &ServerConfig::store, "", {"embedded", "postgres"}));
  list.push_back(text_setting("database-url-file", "BRDFMAP_DATABASE_URL_FILE", "FILE",
                              "--store postgres: the libpq connection string or URI, read from FILE (first line); "
                              "BRDFMAP_DATABASE_URL holds it itself; one of the two is required",
                              &ServerConfig::database_url_file, "a file name"));
  ServerSetting replica = text_setting("replica-id", "BRDFMAP_REPLICA_ID", "ID",
                                       "--store postgres: this replica's name in job leases and result rows",
                                       &ServerConfig::replica_id, "1-128 printable ASCII characters");
  replica.accepts = [](const std::string& t) {
    return !t.empty() && t.size() <= 128 &&
           std::all_of(t.begin(), t.end(), [](char ch) { return ch > 0x20 && ch < 0x7f; });
  };
  replica.default_words = "HOSTNAME-PID";
  list.push_back(std::move(replica));
  list.push_back(integer_setting("lease-seconds", "BRDFMAP_LEASE_SECONDS", "SECONDS",
                                 "--store postgres: a running fit's lease, renewed every third of it; a replica "
                                 "that stops renewing (killed, cut off) loses its fits to the others after it",
                                 &ServerConfig::lease_seconds, 1, 3600));
  list.push_back(integer_setting("poll-interval-ms", "BRDFMAP_POLL_INTERVAL_MS", "MS",
                                 "--store postgres: how often idle workers look for queued fits (a replica also "
                                 "wakes its workers at once for an upload it accepted)",
                                 &ServerConfig::poll_interval_ms, 10, 60000));
  return list;
}

/// Checks `text` against the row's values (ConfigError naming `where` and the values) and stores it.
void apply(const ServerSetting& s, ServerConfig& config, const std::string& text, const std::string& where) {
  bool ok = false;
  if (s.integer) {
    parse_integer(text, s.minimum, s.maximum, &ok);
  } else if (!s.choices.empty()) {
    ok = std::find(s.choices.begin(), s.choices.end(), text) != s.choices.end();
  } else {
    ok = s.accepts ? s.accepts(text) : !text.empty();
  }
  if (!ok) throw ConfigError(where + " expects " + server_setting_values(s) + ", got '" + text + "'");
  s.store_value(config, text);
}

}  // namespace

const std::vector<ServerSetting>& server_settings() {
  static const std::vector<ServerSetting> list = make_settings();
  return list;
}

std::string server_setting_values(const ServerSetting& s) {
  if (s.integer) return "an integer in [" + std::to_string(s.minimum) + ", " + std::to_string(s.maximum) + "]";
  if (s.choices.empty()) return s.value_words;
  std::string words = "one of ";
  for (std::size_t i = 0; i < s.choices.size(); ++i) words += (i ? ", " : "") + s.choices[i];
  return words;
}

std::string server_setting_default(const ServerSetting& s) {
  if (s.default_words) return s.default_words;
  const std::string text = s.text(ServerConfig{});
  return text.empty() ? "none" : text;
}

std::string server_setting_help(const ServerSetting& s) {
  return std::string(s.help) + ": " + server_setting_values(s) + "; default " + server_setting_default(s);
}

namespace {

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
                                 const std::map<std::string, std::string>& env, bool* help,
                                 bool* version) {
  ServerConfig config;
  if (help) *help = false;
  if (version) *version = false;
  for (const auto& s : server_settings()) {
    const auto it = env.find(s.env);
    if (it != env.end()) apply(s, config, it->second, std::string("environment variable ") + s.env);
  }
  std::map<std::string, bool> seen;
  for (std::size_t i = 0; i < args.size(); ++i) {
    const std::string& arg = args[i];
    if (arg == "--help" || arg == "-h") {
      if (help) *help = true;
      continue;
    }
    if (arg == "--version") {
      if (version) *version = true;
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
    const ServerSetting* setting = nullptr;
    for (const auto& s : server_settings()) {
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
    apply(*setting, config, value, "option --" + name);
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
        for (const auto& s : server_settings()) {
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
  for (const auto& s : server_settings()) {
    std::string left = std::string("  --") + s.flag + " " + s.value_name;
    left.resize(std::max<std::size_t>(left.size() + 2, 30), ' ');
    out << left << server_setting_help(s) << "\n" << std::string(30, ' ') << "[" << s.env << "]\n";
  }
  out << "  --help                      show this help\n"
         "  --version                   print the version and exit\n\n"
         "exit codes: 0 stopped by SIGTERM/SIGINT, 1 runtime failure (bind, data directory),\n"
         "2 bad command line or environment\n";
  return out.str();
}

std::string server_version_text() { return std::string("brdfmapd ") + BRDFMAP_VERSION + "\n"; }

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
