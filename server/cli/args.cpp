#include "cli/args.h"

#include <optional>

#include <cmath>
#include <cstdlib>
#include <sstream>

#include "formats/number_text.h"

namespace brdfmap::cli {

std::string ParsedArgs::get(const std::string& name, const std::string& fallback) const {
  auto it = values.find(name);
  return it == values.end() || it->second.empty() ? fallback : it->second.back();
}

const std::vector<std::string>& ParsedArgs::all(const std::string& name) const {
  static const std::vector<std::string> empty;
  auto it = values.find(name);
  return it == values.end() ? empty : it->second;
}

double ParsedArgs::get_double(const std::string& name, double fallback) const {
  if (!has(name)) return fallback;
  const std::string text = get(name);
  const std::optional<double> value = parse_real(text);
  if (!value) throw UsageError("option --" + name + " expects a number, got '" + text + "'");
  return *value;
}

int ParsedArgs::get_int(const std::string& name, int fallback) const {
  if (!has(name)) return fallback;
  const std::string text = get(name);
  const std::optional<int> value = parse_integer(text);
  if (!value) throw UsageError("option --" + name + " expects an integer, got '" + text + "'");
  return *value;
}

ParsedArgs parse_args(const std::vector<std::string>& args, const std::vector<OptionSpec>& specs) {
  ParsedArgs parsed;
  bool only_positional = false;
  for (std::size_t i = 0; i < args.size(); ++i) {
    const std::string& arg = args[i];
    if (only_positional || arg.size() < 2 || arg.compare(0, 2, "--") != 0) {
      parsed.positional.push_back(arg);
      continue;
    }
    if (arg == "--") {
      only_positional = true;
      continue;
    }
    if (arg == "--help" || arg == "-h") {
      parsed.help = true;
      continue;
    }
    std::string name = arg.substr(2);
    std::string value;
    bool inline_value = false;
    if (const auto eq = name.find('='); eq != std::string::npos) {
      value = name.substr(eq + 1);
      name = name.substr(0, eq);
      inline_value = true;
    }
    const OptionSpec* spec = nullptr;
    for (const auto& s : specs) {
      if (s.name == name) spec = &s;
    }
    if (!spec) throw UsageError("unknown option --" + name + " (see --help)");
    if (spec->value_name.empty()) {
      if (inline_value) throw UsageError("option --" + name + " takes no value");
      value.clear();
    } else if (!inline_value) {
      if (i + 1 >= args.size()) {
        throw UsageError("option --" + name + " needs a value " + spec->value_name);
      }
      value = args[++i];
    }
    auto& slot = parsed.values[name];
    if (!slot.empty() && !spec->repeatable) {
      throw UsageError("option --" + name + " given more than once");
    }
    slot.push_back(value);
  }
  return parsed;
}

std::string format_help(const std::string& usage, const std::string& summary,
                        const std::vector<OptionSpec>& specs) {
  std::ostringstream out;
  out << "usage: " << usage << "\n\n" << summary << "\n";
  if (!specs.empty()) out << "\noptions:\n";
  for (const auto& s : specs) {
    std::string left = "  --" + s.name + (s.value_name.empty() ? "" : " " + s.value_name);
    if (left.size() < 28) left.resize(28, ' ');
    else left += "  ";
    out << left << s.help << (s.repeatable ? " (repeatable)" : "") << "\n";
  }
  out << "  --help                    show this help\n";
  return out.str();
}

}  // namespace brdfmap::cli
