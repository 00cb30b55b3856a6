#include "formats/astm_format.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <initializer_list>
#include <optional>
#include <cstdlib>
#include <map>
#include <set>

#include "formats/file_bytes.h"
#include "formats/number_text.h"
#include "formats/pointer_file.h"
#include "formats/spectral_to_rgb.h"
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

/// The columns of the data rows: 4 angles, then the value columns.
struct AstmColumns {
  std::string angle_names[4];
  std::vector<std::string> value_names;
  bool inferred_phi_s = false;  ///< VARS omitted phi_s; the rows carry it as the 4th field
};

bool same_name(const std::string& name, std::initializer_list<const char*> accepted) {
  for (const char* candidate : accepted) {
    const std::string_view c(candidate);
    if (name.size() == c.size() &&
        std::equal(name.begin(), name.end(), c.begin(), [](char a, char b) {
          return std::tolower(static_cast<unsigned char>(a)) == b;
        })) {
      return true;
    }
  }
  return false;
}

bool names_an_angle(const std::string& name) {
  std::string lower;
  for (char c : name) lower += static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return lower.rfind("theta", 0) == 0 || lower.rfind("phi", 0) == 0;
}

std::string joined(const std::vector<std::string>& names) {
  std::string out;
  for (const std::string& n : names) out += (out.empty() ? "" : ",") + n;
  return out;
}

/// The column layout from VARS and the field count of the first data row. Why the one
/// inference: goniometer software writes VARS theta_i,phi_i,theta_s,<values> while its rows
/// carry phi_s as the 4th field; any other disagreement is an error that shows both.
AstmColumns resolve_columns(const std::vector<std::string>& vars, std::size_t row_fields,
                            const std::string& source_name, std::size_t vars_line,
                            std::size_t row_line) {
  AstmColumns columns;
  if (row_fields == vars.size()) {
    if (vars.size() < 5) {
      throw FormatError(where(source_name, vars_line) +
                        ", field VARS: expected 4 angle columns (theta_i, phi_i, theta_s, "
                        "phi_s) and at least 1 value column, got " +
                        std::to_string(vars.size()) + " columns");
    }
    for (std::size_t a = 0; a < 4; ++a) columns.angle_names[a] = vars[a];
    columns.value_names.assign(vars.begin() + 4, vars.end());
    return columns;
  }
  const bool standard_start = vars.size() >= 4 && same_name(vars[0], {"theta_i"}) &&
                              same_name(vars[1], {"phi_i"}) &&
                              same_name(vars[2], {"theta_s", "theta_o", "theta_r"}) &&
                              !names_an_angle(vars[3]);
  if (row_fields == vars.size() + 1 && standard_start) {
    columns.angle_names[0] = vars[0];
    columns.angle_names[1] = vars[1];
    columns.angle_names[2] = vars[2];
    columns.angle_names[3] = "phi_s";
    columns.value_names.assign(vars.begin() + 3, vars.end());
    columns.inferred_phi_s = true;
    return columns;
  }
  std::string hint = "every row needs one field per VARS name";
  if (row_fields == vars.size() + 1) {
    hint = "a missing phi_s is inferred only when VARS starts theta_i,phi_i,theta_s followed by "
           "the value columns";
  }
  throw FormatError(where(source_name, vars_line) + ", field VARS: names " +
                    std::to_string(vars.size()) + " columns (" + excerpt(joined(vars), 80) +
                    ") but the first data row (line " + std::to_string(row_line) + ") has " +
                    std::to_string(row_fields) + " fields; " + hint);
}

/// How the value columns become channels.
struct ValueMapping {
  int channel_count = 3;
  bool spectral = false;
  SpectralWeights weights;   ///< when spectral
  std::string description;   ///< metadata "channel_mapping"; empty for plain R, G, B / one channel
};

ValueMapping resolve_values(const AstmColumns& columns, ChannelMode mode,
                            const std::string& source_name, std::size_t vars_line) {
  const std::vector<std::string>& names = columns.value_names;
  std::vector<double> wavelengths;
  std::optional<std::string> not_wavelength, wavelength_name;
  for (const std::string& name : names) {
    if (const auto nm = wavelength_from_column_name(name)) {
      wavelengths.push_back(*nm);
      if (!wavelength_name) wavelength_name = name;
    } else if (!not_wavelength) {
      not_wavelength = name;
    }
  }
  const std::string field = where(source_name, vars_line) + ", field VARS: ";
  const std::string count_text = std::to_string(names.size()) + " value column" +
                                 (names.size() == 1 ? "" : "s") + " (" +
                                 excerpt(joined(names), 60) + ")" +
                                 (columns.inferred_phi_s ? " after the inferred phi_s" : "");
  bool spectral = false;
  switch (mode) {
    case ChannelMode::automatic:
      if (!not_wavelength) {
        spectral = true;
      } else if (wavelength_name) {
        throw FormatError(field + "mixes columns named by wavelength ('" + *wavelength_name +
                          "') with others ('" + *not_wavelength +
                          "'): name every value column by its wavelength, or read 1 or 3 "
                          "columns in file order (channel mode as-is)");
      } else if (names.size() != 1 && names.size() != 3) {
        throw FormatError(field + count_text +
                          "; brdfmap reads 1 (one channel), 3 (R, G, B in file order) or any "
                          "number of columns named by wavelength such as 465nm,525nm,630nm "
                          "(spectral)");
      }
      break;
    case ChannelMode::spectral:
      if (not_wavelength) {
        throw FormatError(field + "value column '" + excerpt(*not_wavelength) +
                          "' is not named by a wavelength (expected e.g. 465nm): --channels "
                          "spectral needs every value column to be one");
      }
      spectral = true;
      break;
    case ChannelMode::as_is:
      if (names.size() != 1 && names.size() != 3) {
        throw FormatError(field + count_text + "; --channels as-is reads 1 (one channel) or 3 "
                          "(R, G, B in file order)");
      }
      break;
  }
  ValueMapping mapping;
  if (!spectral) {
    mapping.channel_count = names.size() == 1 ? 1 : 3;
    if (wavelength_name) {
      mapping.description = "as-is: " + joined(names) + " taken in file order";
    }
    return mapping;
  }
  for (std::size_t k = 0; k < names.size(); ++k) {
    if (wavelengths[k] < kSpectralMinNm || wavelengths[k] > kSpectralMaxNm) {
      throw FormatError(field + "value column '" + names[k] +
                        "' is outside the 360-830 nm range of the colour-matching functions");
    }
    for (std::size_t j = 0; j < k; ++j) {
      if (wavelengths[j] == wavelengths[k]) {
        throw FormatError(field + "value columns '" + names[j] + "' and '" + names[k] +
                          "' name the same wavelength");
      }
    }
  }
  mapping.spectral = true;
  mapping.channel_count = 3;
  mapping.weights = spectral_to_rgb_weights(wavelengths);
  mapping.description = "spectral: " + joined(names) +
                        " -> linear sRGB (CIE 1931 2-degree, flat spectrum = grey)";
  return mapping;
}

}  // namespace

BrdfTable read_astm_table(std::string_view data, const std::string& source_name,
                          ChannelMode channels) {
  reject_pointer_file(data, source_name);
  if (trim(data).empty()) {
    throw FormatError(source_name +
                      ": empty input: expected an ASTM header with NUM_POINTS and VARS");
  }
  LineReader lines(data);
  std::map<std::string, std::string> header;
  std::map<std::string, std::size_t> header_line;
  std::optional<std::string_view> pending_row;
  std::size_t pending_line = 0;
  while (auto raw = lines.next()) {
    const std::string_view line = trim(*raw);
    // Why blank lines do not end the header: instrument exports put blank lines between groups
    // of keys (NUM_POINTS can come after them); the header ends at the first data row.
    if (line.empty() || line[0] == '#') continue;
    if (starts_like_number(line)) {
      pending_row = line;
      pending_line = lines.line_number();
      break;
    }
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
                      ": header: missing the NUM_POINTS key (expected 'NUM_POINTS n' on a "
                      "header line before the first data row)");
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
  const std::size_t vars_line = header_line["VARS"];
  const std::vector<std::string> vars = split_names(header["VARS"]);
  const std::size_t first_row_fields =
      pending_row ? split_fields(*pending_row, ',').size() : vars.size();
  const AstmColumns columns =
      resolve_columns(vars, first_row_fields, source_name, vars_line, pending_line);
  const ValueMapping mapping = resolve_values(columns, channels, source_name, vars_line);
  const std::size_t field_count = 4 + columns.value_names.size();

  BrdfTable table;
  table.channel_count = mapping.channel_count;
  const std::string* angle_names = columns.angle_names;
  std::vector<double> values(columns.value_names.size());
  // One buffer of fields for every row (one slot more than a row has, to tell "too many"); the
  // samples reserved for NUM_POINTS, bounded by what the bytes can hold (a row is >= 8 bytes).
  std::vector<std::string_view> fields(field_count + 1);
  table.samples.reserve(std::min(static_cast<std::size_t>(num_points), data.size() / 8 + 1));
  auto parse_row = [&](std::string_view line, std::size_t line_no) {
    if (table.samples.size() >= static_cast<std::size_t>(num_points)) {
      throw FormatError(where(source_name, line_no) + ": more data rows than NUM_POINTS " +
                        std::to_string(num_points));
    }
    const std::size_t row_fields = split_fields_into(line, ',', fields.data(), fields.size());
    if (row_fields != field_count) {
      throw FormatError(where(source_name, line_no) + ": expected " + std::to_string(field_count) +
                        " comma-separated fields (VARS" +
                        (columns.inferred_phi_s ? " and the inferred phi_s" : "") + "), got " +
                        std::to_string(row_fields));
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
    for (std::size_t k = 0; k < values.size(); ++k) {
      values[k] = parse_field(fields[4 + k], columns.value_names[k], source_name, line_no);
    }
    if (mapping.spectral) {
      for (std::size_t c = 0; c < 3; ++c) {
        double sum = 0.0;
        for (std::size_t k = 0; k < values.size(); ++k) sum += mapping.weights.weights[c][k] * values[k];
        // Finite inputs times bounded weights stay finite unless they are near DBL_MAX.
        if (!std::isfinite(sum)) {
          throw FormatError(where(source_name, line_no) +
                            ": the spectral values overflow when reduced to RGB");
        }
        s.value[c] = sum;
      }
    } else {
      for (std::size_t c = 0; c < values.size(); ++c) s.value[c] = values[c];
      if (values.size() == 1) s.value[1] = s.value[2] = s.value[0];
    }
    table.samples.push_back(s);
  };
  if (pending_row) parse_row(*pending_row, pending_line);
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
  if (columns.inferred_phi_s) {
    table.metadata["columns_inferred"] =
        "VARS names no phi_s column but the rows carry one more field: read as theta_i, phi_i, "
        "theta_s, phi_s (the standard order)";
  }
  if (!mapping.description.empty()) table.metadata["channel_mapping"] = mapping.description;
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
