// ServerConfig: every setting of brdfmapd, with its default, parsed strictly from the command
// line and the environment (flags win over environment variables).
#pragma once

#include <cstddef>
#include <functional>
#include <map>
#include <stdexcept>
#include <string>
#include <vector>

namespace brdfmap::service {

/// All settings of the service. The initialisers are the defaults; server_settings() reads them.
struct ServerConfig {
  std::string host = "127.0.0.1";    ///< bind address; loopback unless asked otherwise
  int port = 8080;                   ///< 0 = an ephemeral port (printed on the "listening" line)
  std::string data_dir = "./var";    ///< job store: uploads, options, status, results
  int workers = 0;                   ///< fit workers; resolved to the core count when 0 is not asked
  bool workers_given = false;        ///< true when --workers / BRDFMAP_WORKERS was set explicitly
  int queue_size = 64;               ///< queued (not running) fits before POST answers 503
  std::string token_file;            ///< file holding the bearer token (trailing newline stripped)
  std::string token;                 ///< resolved token; empty = no authentication
  std::size_t max_upload_bytes = 64u << 20;  ///< request body limit; MERL files are 34,992,012 B
  int max_preview_px = 1024;         ///< largest preview / plot edge in pixels
  int max_components = 64;           ///< largest M and N a client may ask for
  int max_lights = 16;               ///< most `light` parameters in one preview request
  int request_timeout_s = 30;        ///< socket read/write timeout; also the deadline of a whole request head
  int body_timeout_s = 120;          ///< deadline of a request body, from the end of its head
  int drain_grace_s = 10;            ///< after SIGTERM: requests in flight get this long, then are cut
  int http_threads = 64;             ///< connection threads (each open connection holds one)
  int render_slots = 0;              ///< renders / plots / tables at once; 0 = the core count
  int render_wait_s = 30;            ///< how long a render waits for a slot before 503 (0: none)
  int render_nice = 5;               ///< nice value of the render threads (0 = the HTTP threads')
  std::size_t render_cache_bytes = 64u << 20;  ///< memory for cached renders and plots
  std::string log_level = "info";    ///< trace, debug, info, warn, error, off
  std::string store = "embedded";    ///< embedded (data_dir) or postgres (database_url)
  std::string database_url_file;     ///< file holding the database URL (trailing newline stripped)
  std::string database_url;          ///< resolved libpq connection string; postgres only
  std::string replica_id;            ///< lease owner name; empty = HOSTNAME-PID at start
  int lease_seconds = 30;            ///< a running fit's lease (postgres)
  int poll_interval_ms = 500;        ///< idle workers look for queued fits this often (postgres)
};

/// One setting of brdfmapd as a row: its flag, environment variable, accepted values and help.
/// Its default is read from a default-constructed ServerConfig (the struct's initialisers are
/// the only copy). parse_server_config, --help and the test against docs/service.md's settings
/// table read these rows.
struct ServerSetting {
  const char* flag = "";   ///< without the leading "--", e.g. "queue-size"
  const char* env = "";    ///< environment variable, e.g. "BRDFMAP_QUEUE_SIZE"
  const char* value_name = "";  ///< the value in --help, e.g. "N"
  const char* help = "";   ///< what it sets, one line; its values and default are added from the row
  /// Integer settings: the accepted values, [minimum, maximum].
  bool integer = false;
  long long minimum = 0;
  long long maximum = 0;
  /// Settings with a fixed set of values: the values, in documentation order.
  std::vector<std::string> choices;
  /// Other text settings: the accepted values in words ("an address"); any non-empty text
  /// unless `accepts` says otherwise.
  const char* value_words = "";
  std::function<bool(const std::string&)> accepts;
  /// The default in words where the stored default stands for something else (workers: 0 means
  /// "the number of cores"); nullptr = the default's text ("none" when empty).
  const char* default_words = nullptr;
  /// Stores an accepted value (the text, or the integer it spells).
  std::function<void(ServerConfig&, const std::string&)> store_value;
  /// The setting's value as text.
  std::function<std::string(const ServerConfig&)> text;
};

/// Every setting, in documentation order.
const std::vector<ServerSetting>& server_settings();

/// The accepted values in words: "an integer in [0, 65535]", "one of embedded, postgres", or
/// the row's value_words.
std::string server_setting_values(const ServerSetting& setting);

/// The default in words: default_words, or the text of a default ServerConfig's value ("none"
/// when empty).
std::string server_setting_default(const ServerSetting& setting);

/// The --help line of a setting: "HELP: VALUES; default DEFAULT".
std::string server_setting_help(const ServerSetting& setting);

/// Thrown for a bad command line or environment; main() prints it and exits with status 2.
class ConfigError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Parses the arguments after the program name. `env` maps variable names to values
/// (BRDFMAP_HOST, BRDFMAP_PORT, BRDFMAP_DATA_DIR, BRDFMAP_WORKERS, BRDFMAP_QUEUE_SIZE,
/// BRDFMAP_TOKEN, BRDFMAP_TOKEN_FILE, BRDFMAP_MAX_UPLOAD_BYTES, BRDFMAP_LOG_LEVEL, ...).
/// Sets `*help` and returns defaults when --help is given, `*version` (when not null) when
/// --version is given. Reads the token file. Throws ConfigError naming the flag or variable and
/// the expected form.
ServerConfig parse_server_config(const std::vector<std::string>& args,
                                 const std::map<std::string, std::string>& env, bool* help,
                                 bool* version = nullptr);

/// The --version line: "brdfmapd VERSION\n" (the project's version).
std::string server_version_text();

/// The --help text, listing every flag, its environment variable and default.
std::string server_help_text();

/// The environment of this process as a map (for parse_server_config).
std::map<std::string, std::string> process_environment();

}  // namespace brdfmap::service
