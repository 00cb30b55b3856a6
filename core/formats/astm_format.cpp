#include "formats/astm_format.h"

#include <algorithm>
#include <cctype>
#include <cstdlib>
#include <map>
#include <set>

#include "formats/file_bytes.h"
#include "formats/number_text.h"
#include "math/errors.h"
#include "table/table_grid.h"

namespace brdfmap {
namespace {

std::string where(const std::string& source_name, std::size_t line) {
  return source_name + ": line " + std::to_string(line);
}

bool starts_like_number(std::string_view text) {
  if (text.empty()) return false;
  const char c = text[0];
  return std::isdigit(static_cast<unsigned char>(c)) || c == '-' || c == '+' || c == '.';
}

std::vector<std::string> split_names(std::string_view text) {
  std::vector<std::string> names;
  std::string current;
  for (char c : text) {
    if (c == ',' || c == ' ' || c == '\t') {
      if (!current.empty()) names.push_back(current);
      current.clear();
    } else {
      current += c;
    }
  }
  if (!current.empty()) names.push_back(current);
  return names;
}

double parse_field(std::string_view field, const std::string& name, const std::string& source_name,
                   std::size_t line) {
  const ParsedNumber parsed = parse_number_field(field);
  if (!parsed.ok || parsed.is_nan) {
    throw FormatError(where(source_name, line) + ", field " + name + ": expected a finite number" +
                      (parsed.is_nan ? " (NaN is not allowed in ASTM files)" : "") + ", got '" +
                      excerpt(trim(field)) + "'");
  }
  return parsed.value;
}

}  // namespace

BrdfTable read_astm_table(std::string_view data, const std::string& source_name) {
  if (trim(data).empty()) {
    throw FormatError(source_name +
                      ": empty input: expected an ASTM header with NUM_POINTS and VARS");
  }
  LineReader lines(data);
  std::map<std::string, std::string> header;
  std::map<std::string, std::size_t> header_line;
  std::optional<std::string_view> pending_row;
  bool seen_content = false;
  while (auto raw = lines.next()) {
    const std::string_view line = trim(*raw);
    if (line.empty()) {
      if (seen_content) break;
      continue;
    }
    if (line[0] == '#') continue;
    if (starts_like_number(line)) {
      pending_row = line;
      break;
    }
    seen_content = true;
    const std::size_t end = line.find_first_of(" \t");
    const std::string key(line.substr(0, end));
    const std::string value(end == std::string_view::npos ? "" : trim(line.substr(end)));
    if (header.count(key)) {
      throw FormatError(where(source_name, lines.line_number()) + ": header key " + key +
                        " appears twice (first on line " + std::to_string(header_line[key]) + ")");
    }
    header[key] = value;
    header_line[key] = lines.line_number();
  }
  if (!header.count("NUM_POINTS")) {
    throw FormatError(source_name +
                      ": header: missing the NUM_POINTS key (expected 'NUM_POINTS n')");
  }
  if (!header.count("VARS")) {
    throw FormatError(source_name +
                      ": header: missing the VARS key (expected e.g. "
                      "'VARS theta_i,phi_i,theta_s,phi_s,R,G,B')");
  }
  const std::string& num_text = header["NUM_POINTS"];
  char* num_end = nullptr;
  const long long num_points = std::strtoll(num_text.c_str(), &num_end, 10);
  if (num_text.empty() || *num_end != '\0' || num_points <= 0) {
    throw FormatError(where(source_name, header_line["NUM_POINTS"]) +
                      ", field NUM_POINTS: expected a positive integer, got '" + excerpt(num_text) +
                      "'");
  }
  const std::vector<std::string> vars = split_names(header["VARS"]);
  if (vars.size() < 5) {
    throw FormatError(where(source_name, header_line["VARS"]) +
                      ", field VARS: expected 4 angle "
                      "columns (theta_i, phi_i, theta_s, phi_s) and 1 or 3 value columns, got " +
                      std::to_string(vars.size()) + " columns");
  }
  const std::size_t value_columns = vars.size() - 4;
  if (value_columns != 1 && value_columns != 3) {
    throw FormatError(where(source_name, header_line["VARS"]) +
                      ", field VARS: " + std::to_string(value_columns) +
                      " value columns; brdfmap reads 1 (one "
                      "channel) or 3 (R, G, B). Spectral files must be reduced to RGB or split "
                      "per wavelength first: the reader does not guess which columns are RGB");
  }

  BrdfTable table;
  table.channel_count = static_cast<int>(value_columns);
  const std::string angle_names[4] = {vars[0], vars[1], vars[2], vars[3]};
  auto parse_row = [&](std::string_view line, std::size_t line_no) {
    if (table.samples.size() >= static_cast<std::size_t>(num_points)) {
      throw FormatError(where(source_name, line_no) + ": more data rows than NUM_POINTS " +
                        std::to_string(num_points));
    }
    const std::vector<std::string_view> fields = split_fields(line, ',');
    if (fields.size() != vars.size()) {
      throw FormatError(where(source_name, line_no) + ": expected " + std::to_string(vars.size()) +
                        " comma-separated fields (VARS), got " + std::to_string(fields.size()));
    }
    double angles[4];
    for (std::size_t a = 0; a < 4; ++a)
      angles[a] = parse_field(fields[a], angle_names[a], source_name, line_no);
    for (std::size_t a : {std::size_t{0}, std::size_t{2}}) {
      // Why the tolerance: pi/2 printed with few digits can land a hair above pi/2.
      if (angles[a] < 0.0 || angles[a] > kHalfPi + 1e-9) {
        throw FormatError(where(source_name, line_no) + ", field " + angle_names[a] + ": " +
                          format_shortest(angles[a]) + " is outside [0, pi/2] radians");
      }
      angles[a] = std::min(angles[a], kHalfPi);
    }
    for (std::size_t a : {std::size_t{1}, std::size_t{3}}) {
      if (angles[a] < -kTwoPi - 1e-9 || angles[a] > kTwoPi + 1e-9) {
        throw FormatError(where(source_name, line_no) + ", field " + angle_names[a] + ": " +
                          format_shortest(angles[a]) + " is outside [-2 pi, 2 pi] radians");
      }
      angles[a] = wrap_angle(angles[a]);
    }
    BrdfSample s;
    s.theta_i = angles[0];
    s.phi_i = angles[1];
    s.theta_o = angles[2];
    s.phi_o = angles[3];
    for (std::size_t c = 0; c < value_columns; ++c) {
      s.value[c] = parse_field(fields[4 + c], vars[4 + c], source_name, line_no);
    }
    if (value_columns == 1) s.value[1] = s.value[2] = s.value[0];
    table.samples.push_back(s);
  };
  if (pending_row) parse_row(*pending_row, lines.line_number());
  while (auto raw = lines.next()) {
    const std::string_view line = trim(*raw);
    if (line.empty() || line[0] == '#') continue;
    parse_row(line, lines.line_number());
  }
  if (table.samples.size() != static_cast<std::size_t>(num_points)) {
    throw FormatError(
        where(source_name, header_line["NUM_POINTS"]) + ", field NUM_POINTS: says " +
        std::to_string(num_points) + " data rows, the file has " +
        std::to_string(table.samples.size()) +
        (table.samples.size() < static_cast<std::size_t>(num_points) ? " (truncated?)" : ""));
  }
  grid_if_regular(table);
  for (const auto& [key, value] : header) table.metadata["astm." + key] = value;
  table.metadata["source_format"] = "astm";
  table.metadata["source_file"] = source_name;
  return table;
}

BrdfTable read_astm_table_file(const std::string& path) {
  return read_astm_table(read_file_bytes(path), path);
}

std::string write_astm_table(const BrdfTable& table) {
  if (table.observed_count() == 0) {
    throw InvalidArgument(
        "ASTM output needs at least one observed sample (the format has no "
        "missing marker and NUM_POINTS must be positive)");
  }
  const bool one_channel = table.channel_count == 1;
  std::string out = "# brdfmap BRDF table, angles in radians\n";
  for (const auto& [key, value] : table.metadata) {
    if (key.compare(0, 5, "astm.") != 0) continue;
    const std::string name = key.substr(5);
    if (name == "NUM_POINTS" || name == "VARS" || name.empty()) continue;
    // A key with spaces or a value with a newline would not read back as one header line.
    if (name.find_first_of(" \t\r\n") != std::string::npos) continue;
    std::string clean = value;
    std::replace(clean.begin(), clean.end(), '\n', ' ');
    std::replace(clean.begin(), clean.end(), '\r', ' ');
    out += name + " " + clean + "\n";
  }
  out += "NUM_POINTS " + std::to_string(table.observed_count()) + "\n";
  out += one_channel ? "VARS theta_i,phi_i,theta_s,phi_s,BRDF\n"
                     : "VARS theta_i,phi_i,theta_s,phi_s,R,G,B\n";
  out += "\n";
  for (const BrdfSample& s : table.samples) {
    if (s.missing) continue;
    out += format_shortest(s.theta_i) + "," + format_shortest(s.phi_i) + "," +
           format_shortest(s.theta_o) + "," + format_shortest(s.phi_o);
    for (std::size_t c = 0; c < (one_channel ? 1u : 3u); ++c)
      out += "," + format_shortest(s.value[c]);
    out += "\n";
  }
  return out;
}

}  // namespace brdfmap
