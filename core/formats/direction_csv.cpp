#include "formats/direction_csv.h"

#include <algorithm>
#include <array>
#include <cctype>
#include <cstdio>
#include <optional>

#include "formats/number_text.h"

namespace brdfmap {
namespace {

constexpr const char* kHeader = "theta_i,phi_i,theta_o,phi_o";

std::string lower_compact(std::string_view text) {
  std::string out;
  for (const char c : text) {
    if (c == ' ' || c == '\t') continue;
    out += static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  }
  return out;
}

void append_number(std::string& out, double value) {
  char text[32];
  std::snprintf(text, sizeof text, "%.9g", value);
  out += text;
}

}  // namespace

std::vector<DegreeDirections> parse_direction_csv(std::string_view text,
                                                  const std::string& source_name,
                                                  std::size_t max_rows) {
  std::vector<DegreeDirections> directions;
  LineReader lines(text);
  bool header_seen = false;
  // Columns after the four angles (a table's r,g,b, or eval's own output read back) are
  // carried by every row and ignored: the directions of a table file are its first four columns.
  std::size_t columns = 4;
  std::vector<std::string_view> fields(4);
  while (const auto raw = lines.next()) {
    std::string_view line = *raw;
    if (const auto hash = line.find('#'); hash != std::string_view::npos)
      line = line.substr(0, hash);
    line = trim(line);
    if (line.empty()) continue;
    const std::string where = source_name + ":" + std::to_string(lines.line_number()) + ": ";
    if (!header_seen) {
      const std::string header = lower_compact(line);
      const std::string expected = kHeader;
      if (header != expected && header.rfind(expected + ",", 0) != 0) {
        throw FormatError(where + "expected the header " + kHeader +
                          " (further columns, such as a table's r,g,b, are allowed and ignored)");
      }
      columns = static_cast<std::size_t>(std::count(header.begin(), header.end(), ',')) + 1;
      header_seen = true;
      continue;
    }
    const std::size_t field_count = split_fields_into(line, ',', fields.data(), fields.size());
    if (field_count != columns) {
      throw FormatError(where + "expected " + std::to_string(columns) + " values (" +
                        (columns == 4 ? std::string("theta_i,phi_i,theta_o,phi_o")
                                      : "the header's " + std::to_string(columns) + " columns") +
                        "), got " + std::to_string(field_count));
    }
    DegreeDirections d{};
    for (std::size_t k = 0; k < 4; ++k) {
      const std::optional<double> value = parse_real(trim(fields[k]));
      if (!value) {
        throw FormatError(where + "column " + std::to_string(k + 1) +
                          ": expected a number (degrees), got '" + excerpt(trim(fields[k])) + "'");
      }
      d[k] = *value;
    }
    if (d[0] < 0 || d[0] > 90 || d[2] < 0 || d[2] > 90) {
      throw FormatError(where + "theta_i and theta_o must lie in [0, 90] degrees");
    }
    if (directions.size() >= max_rows) {
      throw TooManyDirections("at most " + std::to_string(max_rows) + " directions per request");
    }
    directions.push_back(d);
  }
  if (!header_seen) {
    throw FormatError(source_name + ": empty (expected the header " + std::string(kHeader) + ")");
  }
  return directions;
}

std::string write_direction_values_csv(const std::vector<DegreeDirections>& directions,
                                       const std::vector<Rgb>& values) {
  std::string out = std::string(kHeader) + ",r,g,b\n";
  for (std::size_t i = 0; i < directions.size() && i < values.size(); ++i) {
    for (const double d : directions[i]) {
      append_number(out, d);
      out += ',';
    }
    append_number(out, values[i][0]);
    out += ',';
    append_number(out, values[i][1]);
    out += ',';
    append_number(out, values[i][2]);
    out += '\n';
  }
  return out;
}

}  // namespace brdfmap
