#include "formats/csv_format.h"

#include <algorithm>
#include <array>
#include <cctype>
#include <limits>
#include <unordered_map>

#include "formats/file_bytes.h"
#include "formats/number_text.h"
#include "formats/pointer_file.h"
#include "math/errors.h"
#include "table/table_grid.h"

namespace brdfmap {
namespace {

const std::array<const char*, 7> kRgbHeader = {"theta_i", "phi_i", "theta_o", "phi_o",
                                               "r",       "g",     "b"};
const char* const kExpectedHeader =
    "'theta_i,phi_i,theta_o,phi_o,r,g,b' or 'theta_i,phi_i,theta_o,phi_o,value'";

std::string lower(std::string_view text) {
  std::string out(text);
  std::transform(out.begin(), out.end(), out.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return out;
}

/// Number of value channels the header announces (1 or 3), or 0 when it is not a header.
int header_channels(const std::string_view* fields, std::size_t count) {
  if (count != 5 && count != 7) return 0;
  for (std::size_t i = 0; i < 4; ++i) {
    if (lower(trim(fields[i])) != kRgbHeader[i]) return 0;
  }
  if (count == 5) return lower(trim(fields[4])) == "value" ? 1 : 0;
  for (std::size_t i = 4; i < 7; ++i) {
    if (lower(trim(fields[i])) != kRgbHeader[i]) return 0;
  }
  return 3;
}

std::string where(const std::string& source_name, std::size_t line) {
  return source_name + ": line " + std::to_string(line);
}

double parse_angle(std::string_view field, const char* name, double lower_deg, double upper_deg,
                   const std::string& source_name, std::size_t line) {
  const ParsedNumber parsed = parse_number_field(field);
  if (!parsed.ok) {
    throw FormatError(where(source_name, line) + ", field " + name +
                      ": expected a finite number of degrees, got '" + excerpt(trim(field)) + "'");
  }
  if (parsed.is_nan) {
    throw FormatError(where(source_name, line) + ", field " + name +
                      ": nan is not allowed in an angle (only value columns may be nan)");
  }
  if (parsed.value < lower_deg || parsed.value > upper_deg) {
    throw FormatError(where(source_name, line) + ", field " + name + ": " +
                      format_shortest(parsed.value) + " is outside [" + format_shortest(lower_deg) +
                      ", " + format_shortest(upper_deg) + "] degrees");
  }
  return parsed.value;
}

/// The table's last data row ended the file without a line end: the file may have been cut.
/// Fewer fields than the header was an error already; a full row cannot be told from a cut
/// inside its last number, except by the grid: when the rows are a grid in its own order and
/// the file stops before the grid's last node, every node after its last row absent, the file
/// was cut (see docs/formats.md). `last` is that row, `rows` the number of rows read.
void reject_cut_grid(const BrdfTable& table, const BrdfSample& last, std::size_t rows,
                     const std::string& source_name, std::size_t line) {
  if (!table.grid) return;
  std::size_t trailing = 0;  // missing nodes after the last node with data, in grid order
  auto node = table.samples.rbegin();
  while (node != table.samples.rend() && node->missing) {
    ++node;
    ++trailing;
  }
  const bool last_row_is_that_node = node != table.samples.rend() &&
                                     node->theta_i == last.theta_i && node->phi_i == last.phi_i &&
                                     node->theta_o == last.theta_o && node->phi_o == last.phi_o;
  const std::size_t absent = table.samples.size() - rows;
  if (!last_row_is_that_node || trailing == 0 || absent < trailing) return;
  throw FormatError(where(source_name, line) + ": the file ends inside or right after this row " +
                    "without a line end, and the " + std::to_string(trailing) +
                    " grid nodes after it have no row: the file looks cut (its last number may "
                    "be cut too); if it is complete, end its last line with a line break");
}

}  // namespace

BrdfTable read_csv_table(std::string_view data, const std::string& source_name) {
  reject_pointer_file(data, source_name);
  BrdfTable table;
  LineReader lines(data);
  int channels = 0;
  std::size_t nan_values = 0;
  const double nan = std::numeric_limits<double>::quiet_NaN();
  // One row per line: reserving for every line end saves the vector's regrowth copies.
  table.samples.reserve(static_cast<std::size_t>(std::count(data.begin(), data.end(), '\n')) + 1);
  // Up to 7 fields are used; one more slot tells "too many" without storing them.
  std::array<std::string_view, 8> fields;
  bool last_row_unterminated = false;
  std::size_t last_row_line = 0;
  while (auto raw = lines.next()) {
    std::string_view line = *raw;
    const std::size_t hash = line.find('#');
    if (hash != std::string_view::npos) {
      const std::string_view comment = trim(line.substr(hash + 1));
      if (hash == 0 && comment.compare(0, 5, "meta ") == 0) {
        const std::string_view entry = trim(comment.substr(5));
        const std::size_t eq = entry.find('=');
        if (eq != std::string_view::npos && eq > 0) {
          table.metadata[std::string(trim(entry.substr(0, eq)))] =
              std::string(trim(entry.substr(eq + 1)));
        }
      }
      line = line.substr(0, hash);
    }
    if (trim(line).empty()) continue;
    const std::size_t field_count = split_fields_into(line, ',', fields.data(), fields.size());
    if (channels == 0) {
      channels = header_channels(fields.data(), field_count);
      if (channels == 0) {
        throw FormatError(where(source_name, lines.line_number()) + ": expected the header " +
                          kExpectedHeader + ", got '" + excerpt(trim(line), 60) + "'");
      }
      continue;
    }
    const std::size_t expected_fields = channels == 3 ? 7 : 5;
    if (field_count != expected_fields) {
      throw FormatError(where(source_name, lines.line_number()) + ": expected " +
                        std::to_string(expected_fields) + " comma-separated fields, got " +
                        std::to_string(field_count) +
                        (lines.line_terminated() ? ""
                                                 : " (the file ends inside this row, without a "
                                                   "line end: it looks cut)"));
    }
    const std::size_t line_no = lines.line_number();
    BrdfSample s;
    s.theta_i =
        degrees_to_radians(parse_angle(fields[0], "theta_i", 0.0, 90.0, source_name, line_no));
    s.phi_i = wrap_angle(
        degrees_to_radians(parse_angle(fields[1], "phi_i", -360.0, 360.0, source_name, line_no)));
    s.theta_o =
        degrees_to_radians(parse_angle(fields[2], "theta_o", 0.0, 90.0, source_name, line_no));
    s.phi_o = wrap_angle(
        degrees_to_radians(parse_angle(fields[3], "phi_o", -360.0, 360.0, source_name, line_no)));
    for (int c = 0; c < channels; ++c) {
      const std::string_view field = fields[4 + static_cast<std::size_t>(c)];
      const ParsedNumber parsed = parse_number_field(field);
      if (!parsed.ok) {
        throw FormatError(where(source_name, line_no) + ", field " +
                          (channels == 3 ? kRgbHeader[4 + static_cast<std::size_t>(c)] : "value") +
                          ": expected a finite number or nan, got '" + excerpt(trim(field)) + "'");
      }
      if (parsed.is_nan) {
        ++nan_values;
        s.missing = true;
      }
      s.value[static_cast<std::size_t>(c)] = parsed.value;
    }
    if (channels == 1) s.value[1] = s.value[2] = s.value[0];
    // One NaN channel makes the whole sample missing: BrdfSample has one missing flag.
    if (s.missing) s.value = {nan, nan, nan};
    table.samples.push_back(s);
    last_row_unterminated = !lines.line_terminated();
    last_row_line = line_no;
  }
  if (channels == 0) {
    throw FormatError(source_name + ": empty input: expected the header " + kExpectedHeader);
  }
  if (table.samples.empty()) {
    throw FormatError(source_name + ": no data rows after the header (line " +
                      std::to_string(lines.line_number()) + ")");
  }
  table.channel_count = channels;
  const BrdfSample last_row = table.samples.back();
  const std::size_t rows = table.samples.size();
  grid_if_regular(table);
  if (last_row_unterminated) reject_cut_grid(table, last_row, rows, source_name, last_row_line);
  table.metadata["source_format"] = "csv";
  table.metadata["source_file"] = source_name;
  table.metadata["source_nan_count"] = std::to_string(nan_values);
  return table;
}

BrdfTable read_csv_table_file(const std::string& path) {
  return read_csv_table(read_file_bytes(path), path);
}

std::string write_csv_table(const BrdfTable& table) {
  std::string out = "# brdfmap BRDF table: angles in degrees, nan = missing\n";
  for (const auto& [key, value] : table.metadata) {
    std::string clean = key + "=" + value;
    // A newline inside a metadata value would end the comment and corrupt the file.
    std::replace(clean.begin(), clean.end(), '\n', ' ');
    std::replace(clean.begin(), clean.end(), '\r', ' ');
    out += "# meta " + clean + "\n";
  }
  out += table.channel_count == 1 ? "theta_i,phi_i,theta_o,phi_o,value\n"
                                  : "theta_i,phi_i,theta_o,phi_o,r,g,b\n";
  // Gridded tables repeat the same few angles: cache their exact degree text.
  std::unordered_map<double, std::string> angle_text;
  auto angle = [&angle_text](double radians) -> const std::string& {
    auto it = angle_text.find(radians);
    if (it == angle_text.end()) {
      it = angle_text.emplace(radians, format_shortest(exact_degrees(radians))).first;
    }
    return it->second;
  };
  const int channels = table.channel_count == 1 ? 1 : 3;
  // About 80 bytes a row: one allocation for the whole text instead of doubling steps.
  out.reserve(out.size() + 80 * table.samples.size());
  for (const BrdfSample& s : table.samples) {
    out += angle(s.theta_i);
    out += ',';
    out += angle(s.phi_i);
    out += ',';
    out += angle(s.theta_o);
    out += ',';
    out += angle(s.phi_o);
    for (int c = 0; c < channels; ++c) {
      out += ',';
      if (s.missing) {
        out += "nan";
      } else {
        append_shortest(out, s.value[static_cast<std::size_t>(c)]);
      }
    }
    out += '\n';
  }
  return out;
}

}  // namespace brdfmap
