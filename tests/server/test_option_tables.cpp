// The option rows against every copy that shows them outside the code: api/openapi.yaml (the
// createFit query parameters, the FitOptions schema, the lobe's enumerations), the docs' option
// tables and brdfmapd's settings (docs/service.md). Each copy is compared in full (type, enumeration in order, default, bounds,
// help), not by name only, so a default, range or name changed in one place fails here.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cctype>
#include <fstream>
#include <iterator>
#include <map>
#include <set>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "daemon/server_config.h"
#include "fit/fit_option_table.h"

using brdfmap::FitOptionKind;
using brdfmap::FitOptionRow;
using nlohmann::json;

namespace {

json openapi() {
  std::ifstream file(BRDFMAP_OPENAPI_JSON);
  REQUIRE(file);
  return json::parse(file);
}

std::string read_doc(const std::string& name) {
  std::ifstream file(std::string(BRDFMAP_SOURCE_DIR) + "/" + name);
  REQUIRE(file);
  return std::string((std::istreambuf_iterator<char>(file)), std::istreambuf_iterator<char>());
}

/// The rows of the markdown table whose header line starts with `header` (separator skipped).
std::vector<std::string> markdown_table(const std::string& text, const std::string& header) {
  std::vector<std::string> rows;
  std::size_t at = text.find("\n" + header);
  REQUIRE(at != std::string::npos);
  at = text.find('\n', at + 1);             // end of the header line
  at = text.find('\n', at + 1);             // end of the separator line
  while (at != std::string::npos && at + 1 < text.size() && text[at + 1] == '|') {
    const std::size_t end = text.find('\n', at + 1);
    rows.push_back(text.substr(at + 1, end - at - 1));
    at = end;
  }
  return rows;
}

const char* json_type(FitOptionKind kind) {
  switch (kind) {
    case FitOptionKind::text: return "string";
    case FitOptionKind::integer: return "integer";
    case FitOptionKind::number: return "number";
    case FitOptionKind::boolean: return "boolean";
  }
  return "?";
}

/// An option's text as the JSON value of its kind.
json typed(FitOptionKind kind, const std::string& text) {
  switch (kind) {
    case FitOptionKind::text: return text;
    case FitOptionKind::integer: return std::stoll(text);
    case FitOptionKind::number: return std::stod(text);
    case FitOptionKind::boolean: return text == "true";
  }
  return nullptr;
}

/// A bound as the JSON number of the option's kind.
json bound(FitOptionKind kind, double value) {
  if (kind == FitOptionKind::integer) return static_cast<long long>(value);
  return value;
}

/// The schema a row stands for, without its default: type, the enumeration in order, and the
/// hull of the accepted values (a preset option's 0 lowers the minimum to 0; OpenAPI 3.0 has
/// no gap between 0 and the range, which the validation reports in words).
json value_schema(const FitOptionRow& row) {
  json schema = {{"type", json_type(row.kind)}};
  if (!row.names.empty()) schema["enum"] = row.names;
  if (row.range) {
    const bool zero = row.range->zero_is_preset && row.range->minimum >= 0.0;
    schema["minimum"] = bound(row.kind, zero ? 0.0 : row.range->minimum);
    if (row.range->minimum_excluded && !zero) schema["exclusiveMinimum"] = true;
    schema["maximum"] = bound(row.kind, row.range->maximum);
    if (row.range->maximum_excluded) schema["exclusiveMaximum"] = true;
  }
  return schema;
}

/// A schema without its prose (the one part that is not the row's).
json without_description(json schema) {
  schema.erase("description");
  return schema;
}

/// docs/fitting.md's option table line of a row.
std::string doc_line(const FitOptionRow& row) {
  const std::string flag = std::string("`--") + row.flag + (row.metavar[0] ? std::string(" ") + row.metavar : "") + "`";
  const std::string older = row.absent_in_older_documents ? "`" + *row.absent_in_older_documents + "`" : "";
  return "| " + flag + " | `" + row.key + "` | " + row.help + " | " + brdfmap::fit_option_values(row) + " | " +
         brdfmap::fit_option_default(row) + " | " + older + " |";
}

}  // namespace

TEST_CASE("fit options: api/openapi.yaml's createFit query parameters are the rows", "[options]") {
  const json spec = openapi();
  std::map<std::string, json> query;
  for (const json& p : spec.at("paths").at("/v1/fits").at("post").at("parameters")) {
    if (p.value("in", "") == "query") query[p.at("name").get<std::string>()] = p;
  }
  std::set<std::string> keys;
  for (const FitOptionRow& row : brdfmap::fit_option_table()) {
    keys.insert(row.key);
    INFO("option " << row.key);
    REQUIRE(query.count(row.key) == 1);
    json expected = value_schema(row);
    expected["default"] = typed(row.kind, row.default_text());
    INFO("api/openapi.yaml " << query[row.key].at("schema").dump() << ", the row " << expected.dump());
    CHECK(query[row.key].at("schema") == expected);
    // The prose explains; the default and the range are the schema's (from the row) alone,
    // but for the gap the schema cannot show: between a preset option's 0 and its range.
    const std::string description = query[row.key].at("description").get<std::string>();
    CHECK(description.find("default") == std::string::npos);
    if (row.range && row.range->zero_is_preset && row.kind == FitOptionKind::integer && row.range->minimum > 1) {
      CHECK(description.find("otherwise at least " + std::to_string(static_cast<long long>(row.range->minimum))) !=
            std::string::npos);
    }
  }
  for (const auto& [name, parameter] : query) {
    INFO("createFit query parameter " << name);
    CHECK((keys.count(name) == 1 || name == "format" || name == "encoding" || name == "name"));
  }
}

TEST_CASE("fit options: api/openapi.yaml's FitOptions schema is the rows", "[options]") {
  const json spec = openapi();
  const json& schema = spec.at("components").at("schemas").at("FitOptions");
  CHECK(schema.at("additionalProperties") == false);
  const json& properties = schema.at("properties");
  std::set<std::string> required, keys;
  for (const FitOptionRow& row : brdfmap::fit_option_table()) {
    keys.insert(row.key);
    INFO("option " << row.key);
    REQUIRE(properties.contains(row.key));
    // A document written before the option existed stands for its legacy value: the schema's
    // default (the value an absent property means); the others are required.
    json expected = value_schema(row);
    if (row.absent_in_older_documents) {
      expected["default"] = typed(row.kind, *row.absent_in_older_documents);
    } else {
      required.insert(row.key);
    }
    INFO("api/openapi.yaml " << properties.at(row.key).dump() << ", the row " << expected.dump());
    CHECK(without_description(properties.at(row.key)) == expected);
  }
  std::set<std::string> names;
  for (const auto& [name, value] : properties.items()) names.insert(name);
  CHECK(names == keys);
  CHECK(schema.at("required").get<std::set<std::string>>() == required);
}

/// Every enumeration of a property named `property` anywhere in `node` (lobes appear in fit.json
/// and in the viewer model).
void collect_enums(const json& node, const std::string& property, std::vector<json>& found) {
  if (node.is_object()) {
    if (node.contains("properties") && node["properties"].is_object() && node["properties"].contains(property) &&
        node["properties"][property].contains("enum")) {
      found.push_back(node["properties"][property]["enum"]);
    }
    for (const auto& [key, value] : node.items()) collect_enums(value, property, found);
  } else if (node.is_array()) {
    for (const json& value : node) collect_enums(value, property, found);
  }
}

TEST_CASE("fit options: the lobes' density form and profile names in api/openapi.yaml", "[options]") {
  const json spec = openapi();
  std::vector<json> forms, profiles;
  collect_enums(spec.at("components").at("schemas"), "form", forms);
  CHECK(forms.size() == 2);  // DensityLobe (fit.json) and the viewer model's lobe
  for (const json& names : forms) CHECK(names == brdfmap::enum_names<brdfmap::DensityForm>());
  const json& lobe = spec.at("components").at("schemas").at("DensityLobe").at("properties");
  CHECK(lobe.at("profile").at("enum") == brdfmap::enum_names<brdfmap::ProfileShape>());
}

TEST_CASE("fit options: docs/fitting.md's option table is the rows", "[options]") {
  const std::vector<std::string> lines = markdown_table(read_doc("docs/fitting.md"), "| flag | key |");
  const std::vector<FitOptionRow>& rows = brdfmap::fit_option_table();
  CHECK(lines.size() == rows.size());
  for (std::size_t i = 0; i < rows.size(); ++i) {
    INFO("option " << rows[i].key);
    REQUIRE(i < lines.size());
    CHECK(lines[i] == doc_line(rows[i]));  // Catch prints both lines
  }
}

TEST_CASE("fit options: docs/fitting.md's preset table is resolve_quality_preset", "[options]") {
  const std::vector<std::string> lines = markdown_table(read_doc("docs/fitting.md"), "| preset |");
  const std::vector<std::string> presets = brdfmap::enum_names<brdfmap::Quality>();
  REQUIRE(lines.size() == presets.size());
  for (std::size_t i = 0; i < presets.size(); ++i) {
    brdfmap::FitOptions options;
    options.quality = brdfmap::parse_enum<brdfmap::Quality>(presets[i]);
    const brdfmap::FitOptions r = brdfmap::resolve_quality_preset(options);
    REQUIRE(r.m_components == r.n_components);  // the table's one "M = N" column
    auto text = [&](const char* key) { return brdfmap::find_fit_option(key)->text(r); };
    const std::string name = presets[i] + (options.quality == brdfmap::FitOptions{}.quality ? " (default)" : "");
    CHECK(lines[i] == "| " + name + " | " + text("M") + " | " + text("theta_bins") + " × " + text("phi_bins") +
                          " | " + text("max_outer_iterations") + " | " + text("max_inner_iterations") + " | " +
                          text("tolerance") + " |");
  }
}

namespace {

/// docs/service.md's settings table line of a brdfmapd setting.
std::string setting_line(const brdfmap::service::ServerSetting& s) {
  return std::string("| `--") + s.flag + " " + s.value_name + "` | `" + s.env + "` | " +
         brdfmap::service::server_setting_values(s) + " | " + brdfmap::service::server_setting_default(s) + " | " +
         s.help + " |";
}

}  // namespace

TEST_CASE("daemon settings: docs/service.md's settings table is the rows", "[options]") {
  const std::vector<std::string> lines = markdown_table(read_doc("docs/service.md"), "| option | environment |");
  const auto& settings = brdfmap::service::server_settings();
  REQUIRE(lines.size() == settings.size() + 2);
  for (std::size_t i = 0; i < settings.size(); ++i) {
    INFO("setting --" << settings[i].flag);
    CHECK(lines[i] == setting_line(settings[i]));
  }
  CHECK(lines[settings.size()] == "| `--help` | | | | list the settings and exit |");
  CHECK(lines.back() == "| `--version` | | | | print `brdfmapd VERSION` and exit |");
}

TEST_CASE("daemon settings: defaults from ServerConfig, values enforced, --help from the rows", "[options]") {
  using brdfmap::service::ConfigError;
  using brdfmap::service::ServerConfig;
  std::set<std::string> flags, envs;
  const std::string help = brdfmap::service::server_help_text();
  for (const auto& s : brdfmap::service::server_settings()) {
    INFO("setting --" << s.flag);
    CHECK(flags.insert(s.flag).second);
    CHECK(envs.insert(s.env).second);
    CHECK(std::string(s.help).find("default") == std::string::npos);
    CHECK(help.find(brdfmap::service::server_setting_help(s)) != std::string::npos);
    // Without flags or environment a setting holds its default (the rows read it from a default
    // ServerConfig; a default in words, such as the core count, is resolved at parsing).
    const std::string defaults = s.text(ServerConfig{});
    bool shown = false;
    if (!s.default_words) CHECK(s.text(brdfmap::service::parse_server_config({}, {}, &shown)) == defaults);
    auto parse = [&](const std::string& value) {
      std::vector<std::string> args = {std::string("--") + s.flag, value};
      std::map<std::string, std::string> env;
      if (std::string(s.flag) == "database-url-file" || std::string(s.flag) == "replica-id" ||
          std::string(s.flag) == "lease-seconds" || std::string(s.flag) == "poll-interval-ms") {
        args.insert(args.end(), {"--store", "postgres"});
        env["BRDFMAP_DATABASE_URL"] = "postgresql://db";
      }
      return brdfmap::service::parse_server_config(args, env, &shown);
    };
    if (s.integer) {
      CHECK_NOTHROW(parse(std::to_string(s.minimum)));
      CHECK(s.text(parse(std::to_string(s.maximum))) == std::to_string(s.maximum));
      CHECK_THROWS_WITH(parse(std::to_string(s.minimum - 1)), Catch::Contains(brdfmap::service::server_setting_values(s)));
      CHECK_THROWS_AS(parse(std::to_string(s.maximum + 1)), ConfigError);
      CHECK_NOTHROW(parse(defaults));
    } else if (!s.choices.empty()) {
      CHECK(std::count(s.choices.begin(), s.choices.end(), defaults) == 1);
      CHECK_THROWS_WITH(parse("no-such-value"), Catch::Contains(brdfmap::service::server_setting_values(s)));
    } else {
      CHECK_THROWS_WITH(parse(""), Catch::Contains(brdfmap::service::server_setting_values(s)));
    }
  }
}

TEST_CASE("daemon settings: docs/scale-out.md's settings table agrees with the rows", "[options]") {
  // Its rows explain the replicas' settings in their own words; each flag's default named there
  // must be the row's.
  const std::vector<std::string> lines = markdown_table(read_doc("docs/scale-out.md"), "| setting | default |");
  REQUIRE(!lines.empty());
  std::size_t compared = 0;
  for (const std::string& line : lines) {
    // The cells between the pipes, trimmed (no cell of this table holds a pipe).
    std::vector<std::string> cells;
    for (std::size_t at = 1, next; (next = line.find('|', at)) != std::string::npos; at = next + 1) {
      std::string cell = line.substr(at, next - at);
      cell.erase(0, cell.find_first_not_of(' '));
      cell.erase(cell.find_last_not_of(' ') + 1);
      cells.push_back(cell);
    }
    REQUIRE(cells.size() == 3);
    const std::string& setting_cell = cells[0];
    std::string default_cell = cells[1];
    default_cell.erase(std::remove(default_cell.begin(), default_cell.end(), '`'), default_cell.end());
    for (const auto& s : brdfmap::service::server_settings()) {
      const std::string flag = std::string("`--") + s.flag;
      const std::size_t at = setting_cell.find(flag);
      // The flag itself, not a longer one that starts like it.
      if (at == std::string::npos || std::isalnum(static_cast<unsigned char>(setting_cell[at + flag.size()])) ||
          setting_cell[at + flag.size()] == '-') {
        continue;
      }
      INFO(line);
      if (!default_cell.empty() && default_cell != "required") {
        CHECK(default_cell == brdfmap::service::server_setting_default(s));
        ++compared;
      }
    }
  }
  CHECK(compared >= 4);
}

TEST_CASE("fit options: the defaults docs/fitting.md's sections mark are the rows'", "[options]") {
  // A section such as "**Amplitude** (`--amplitude`): `free` (**default**; ..." explains the
  // values in prose; the one it marks as the default must be the row's.
  const std::string doc = read_doc("docs/fitting.md");
  std::size_t compared = 0;
  for (const FitOptionRow& row : brdfmap::fit_option_table()) {
    const std::size_t section = doc.find(std::string("** (`--") + row.flag + "`");
    if (section == std::string::npos) continue;
    INFO("option " << row.key);
    // Within the section: up to the next one ("\n**").
    const std::size_t marker = doc.find("(**default**", section);
    if (marker == std::string::npos || marker > doc.find("\n**", section)) continue;
    const std::size_t close = doc.rfind('`', marker);
    const std::size_t open = doc.rfind('`', close - 1);
    CHECK(doc.substr(open + 1, close - open - 1) == row.default_text());
    ++compared;
  }
  CHECK(compared >= 8);
}
