// A small, strict command-line parser shared by every brdfmap subcommand.
// Options may stand before or after positional arguments; `--name value` and `--name=value`
// are both accepted; unknown options and missing values are usage errors (exit code 2).
#pragma once

#include <map>
#include <stdexcept>
#include <string>
#include <vector>

namespace brdfmap::cli {

/// Exit codes of the brdfmap CLI (documented in docs/fitting.md and docs/formats.md).
enum ExitCode : int {
  kExitOk = 0,
  kExitFailure = 1,     ///< the operation ran but failed (e.g. a fit with status "failed")
  kExitUsage = 2,       ///< bad command line
  kExitBadInput = 3,    ///< an input file is malformed (FormatError) or an argument invalid
  kExitIo = 4,          ///< a file could not be read or written
};

class UsageError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct OptionSpec {
  std::string name;        ///< without the leading "--"
  std::string value_name;  ///< empty for a flag that takes no value
  std::string help;
  bool repeatable = false;
};

struct ParsedArgs {
  std::vector<std::string> positional;
  std::map<std::string, std::vector<std::string>> values;  ///< flags map to {""}
  bool help = false;

  bool has(const std::string& name) const { return values.count(name) > 0; }
  /// Last value of an option, or `fallback` when absent.
  std::string get(const std::string& name, const std::string& fallback = "") const;
  const std::vector<std::string>& all(const std::string& name) const;
  /// Parses the last value as a number; UsageError names the option when it is not one.
  double get_double(const std::string& name, double fallback) const;
  int get_int(const std::string& name, int fallback) const;
};

/// Parses args (without the program and subcommand names). Throws UsageError.
ParsedArgs parse_args(const std::vector<std::string>& args, const std::vector<OptionSpec>& specs);

/// "usage: ..." followed by one line per option.
std::string format_help(const std::string& usage, const std::string& summary,
                        const std::vector<OptionSpec>& specs);

}  // namespace brdfmap::cli
