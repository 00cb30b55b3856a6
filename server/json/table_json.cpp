// The JSON table format: reader and writer.
#include "json/table_json.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <nlohmann/json.hpp>
#include <unordered_map>
#include <vector>

#include "formats/file_bytes.h"
#include "formats/number_text.h"
#include "math/errors.h"
#include "table/table_grid.h"

namespace brdfmap {
namespace {

using nlohmann::json;

const char* const kColumnNames[7] = {"theta_i", "phi_i", "theta_o", "phi_o", "r", "g", "b"};

std::string element_name(std::size_t row, std::size_t element, std::size_t row_length) {
  const char* name = row_length == 5 && element == 4 ? "value" : kColumnNames[element];
  return "samples[" + std::to_string(row) + "][" + std::to_string(element) + "] (" + name + ")";
}

double read_angle(const json& element, std::size_t row, std::size_t index, std::size_t row_length,
                  double lower, double upper, const std::string& source_name) {
  if (!element.is_number()) {
    throw FormatError(source_name + ": " + element_name(row, index, row_length) +
                      ": expected a number of degrees, got " +
                      (element.is_null() ? std::string("null (not allowed in an angle)")
                                         : std::string(element.type_name())));
  }
  const double value = element.get<double>();
  if (!(value >= lower && value <= upper)) {
    throw FormatError(source_name + ": " + element_name(row, index, row_length) + ": " +
                      format_shortest(value) + " is outside [" + format_shortest(lower) + ", " +
                      format_shortest(upper) + "] degrees");
  }
  return value;
}

}  // namespace

BrdfTable read_json_table(std::string_view data, const std::string& source_name) {
  if (data.find_first_not_of(" \t\r\n") == std::string_view::npos) {
    throw FormatError(source_name + ": empty input: expected a JSON object {\"samples\": [...]}");
  }
  // Why: the JSON parser takes a NUL byte for the end of the input, so "{...}\0anything" would
  // pass as the document before the NUL. No JSON text holds a raw NUL.
  if (const auto nul = data.find('\0'); nul != std::string_view::npos) {
    throw FormatError(source_name + ": a NUL byte at byte offset " + std::to_string(nul) +
                      ": JSON text cannot contain one (nothing may follow the document)");
  }
  json document;
  // Duplicate keys: the parser would keep the last one silently, so a second "samples" could
  // hide the rows a reader of the first one sees. One set of keys per open object.
  std::vector<std::vector<std::string>> keys;
  const json::parser_callback_t unique_keys = [&](int, json::parse_event_t event, json& parsed) {
    if (event == json::parse_event_t::object_start) {
      keys.emplace_back();
    } else if (event == json::parse_event_t::object_end) {
      if (!keys.empty()) keys.pop_back();
    } else if (event == json::parse_event_t::key && !keys.empty()) {
      const std::string key = parsed.get<std::string>();
      auto& seen = keys.back();
      if (std::find(seen.begin(), seen.end(), key) != seen.end()) {
        throw FormatError(source_name + ": duplicate key \"" + excerpt(key) +
                          "\" in an object (each key may appear once)");
      }
      seen.push_back(key);
    }
    return true;
  };
  try {
    document = json::parse(data.begin(), data.end(), unique_keys);
  } catch (const json::parse_error& e) {
    throw FormatError(source_name + ": invalid JSON at byte offset " + std::to_string(e.byte) +
                      ": " + e.what());
  } catch (const json::exception& e) {
    // Why: a number beyond the double range (1e999) is out_of_range, not parse_error.
    throw FormatError(source_name + ": invalid JSON: " + e.what());
  }
  if (!document.is_object()) {
    throw FormatError(source_name + ": expected a JSON object with a \"samples\" array, got " +
                      std::string(document.type_name()));
  }
  for (const auto& item : document.items()) {
    if (item.key() != "samples" && item.key() != "metadata") {
      throw FormatError(source_name + ": unknown key \"" + excerpt(item.key()) +
                        "\" (expected \"samples\" and optionally \"metadata\")");
    }
  }
  if (!document.contains("samples")) {
    throw FormatError(source_name + ": missing the key \"samples\" (an array of rows)");
  }
  const json& rows = document["samples"];
  if (!rows.is_array() || rows.empty()) {
    throw FormatError(
        source_name + ": \"samples\" must be a non-empty array of rows, got " +
        (rows.is_array() ? std::string("an empty array") : std::string(rows.type_name())));
  }
  BrdfTable table;
  if (document.contains("metadata")) {
    const json& metadata = document["metadata"];
    if (!metadata.is_object()) {
      throw FormatError(source_name + ": \"metadata\" must be an object, got " +
                        std::string(metadata.type_name()));
    }
    for (const auto& item : metadata.items()) {
      const json& value = item.value();
      if (value.is_string()) {
        table.metadata[item.key()] = value.get<std::string>();
      } else if (value.is_number() || value.is_boolean()) {
        table.metadata[item.key()] = value.dump();
      } else {
        throw FormatError(source_name + ": metadata[\"" + excerpt(item.key()) +
                          "\"]: expected a string, number or boolean, got " +
                          std::string(value.type_name()));
      }
    }
  }
  const double nan = std::numeric_limits<double>::quiet_NaN();
  std::size_t row_length = 0;
  std::size_t null_values = 0;
  table.samples.reserve(rows.size());
  for (std::size_t r = 0; r < rows.size(); ++r) {
    const json& row = rows[r];
    if (!row.is_array()) {
      throw FormatError(source_name + ": samples[" + std::to_string(r) +
                        "]: expected an array of 5 or 7 numbers, got " +
                        std::string(row.type_name()));
    }
    if (r == 0) {
      row_length = row.size();
      if (row_length != 5 && row_length != 7) {
        throw FormatError(source_name +
                          ": samples[0]: expected 7 elements (theta_i, phi_i, "
                          "theta_o, phi_o, r, g, b) or 5 (..., value), got " +
                          std::to_string(row_length));
      }
    } else if (row.size() != row_length) {
      throw FormatError(source_name + ": samples[" + std::to_string(r) + "]: expected " +
                        std::to_string(row_length) + " elements like samples[0], got " +
                        std::to_string(row.size()));
    }
    BrdfSample s;
    s.theta_i = degrees_to_radians(read_angle(row[0], r, 0, row_length, 0.0, 90.0, source_name));
    s.phi_i = wrap_angle(
        degrees_to_radians(read_angle(row[1], r, 1, row_length, -360.0, 360.0, source_name)));
    s.theta_o = degrees_to_radians(read_angle(row[2], r, 2, row_length, 0.0, 90.0, source_name));
    s.phi_o = wrap_angle(
        degrees_to_radians(read_angle(row[3], r, 3, row_length, -360.0, 360.0, source_name)));
    for (std::size_t c = 0; c + 4 < row_length; ++c) {
      const json& element = row[4 + c];
      if (element.is_null()) {
        ++null_values;
        s.missing = true;
      } else if (element.is_number()) {
        s.value[c] = element.get<double>();
      } else {
        throw FormatError(source_name + ": " + element_name(r, 4 + c, row_length) +
                          ": expected a number or null, got " + std::string(element.type_name()));
      }
    }
    if (row_length == 5) s.value[1] = s.value[2] = s.value[0];
    // One null channel makes the whole sample missing: BrdfSample has one missing flag.
    if (s.missing) s.value = {nan, nan, nan};
    table.samples.push_back(s);
  }
  table.channel_count = row_length == 5 ? 1 : 3;
  grid_if_regular(table);
  table.metadata["source_format"] = "json";
  table.metadata["source_file"] = source_name;
  table.metadata["source_nan_count"] = std::to_string(null_values);
  return table;
}

BrdfTable read_json_table_file(const std::string& path) {
  return read_json_table(read_file_bytes(path), path);
}

std::string write_json_table(const BrdfTable& table) {
  json metadata = json::object();
  for (const auto& [key, value] : table.metadata) metadata[key] = value;
  // replace: metadata copied from other formats may hold bytes that are not UTF-8.
  std::string out =
      "{\n  \"metadata\": " + metadata.dump(-1, ' ', false, json::error_handler_t::replace) +
      ",\n  \"samples\": [";
  // Gridded tables repeat the same few angles: cache their exact degree text.
  std::unordered_map<double, std::string> angle_text;
  auto angle = [&angle_text](double radians) -> const std::string& {
    auto it = angle_text.find(radians);
    if (it == angle_text.end()) {
      it = angle_text.emplace(radians, format_shortest(exact_degrees(radians))).first;
    }
    return it->second;
  };
  const std::size_t channels = table.channel_count == 1 ? 1 : 3;
  // About 100 bytes a row: one allocation for the whole text instead of doubling steps.
  out.reserve(out.size() + 100 * table.samples.size());
  for (std::size_t i = 0; i < table.samples.size(); ++i) {
    const BrdfSample& s = table.samples[i];
    out += i == 0 ? "\n    [" : ",\n    [";
    out += angle(s.theta_i);
    out += ", ";
    out += angle(s.phi_i);
    out += ", ";
    out += angle(s.theta_o);
    out += ", ";
    out += angle(s.phi_o);
    for (std::size_t c = 0; c < channels; ++c) {
      // JSON has no NaN: a missing (or non-finite) value is null.
      out += ", ";
      if (s.missing || !std::isfinite(s.value[c])) {
        out += "null";
      } else {
        append_shortest(out, s.value[c]);
      }
    }
    out += "]";
  }
  out += "\n  ]\n}\n";
  return out;
}

}  // namespace brdfmap
