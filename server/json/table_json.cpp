// The JSON table format: reader and writer.
#include "json/table_json.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <nlohmann/json.hpp>
#include <array>
#include <unordered_map>
#include <unordered_set>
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

/// One element of a row as the parser delivered it (a row keeps at most 7).
struct Element {
  enum class Kind { number, null, other } kind = Kind::number;
  double value = 0.0;
  const char* type_name = "number";  ///< for the error message when not a number
};

double read_angle(const Element& element, std::size_t row, std::size_t index,
                  std::size_t row_length, double lower, double upper,
                  const std::string& source_name) {
  if (element.kind != Element::Kind::number) {
    throw FormatError(source_name + ": " + element_name(row, index, row_length) +
                      ": expected a number of degrees, got " +
                      (element.kind == Element::Kind::null
                           ? std::string("null (not allowed in an angle)")
                           : std::string(element.type_name)));
  }
  const double value = element.value;
  if (!(value >= lower && value <= upper)) {
    throw FormatError(source_name + ": " + element_name(row, index, row_length) + ": " +
                      format_shortest(value) + " is outside [" + format_shortest(lower) + ", " +
                      format_shortest(upper) + "] degrees");
  }
  return value;
}

/// The streaming (SAX) reader of a JSON table: samples go straight into the table as each row
/// ends, so memory stays a small multiple of the body (a 64-byte sample per row of at least 16
/// bytes of text), never a document tree (which took ~75 times the body); anything that cannot
/// be a table is refused at the event that shows it (the first '[' of a body of '[', an unknown
/// key), before the rest is parsed. Duplicate keys are found with a hash set: linear.
class TableSax : public nlohmann::json_sax<json> {
 public:
  TableSax(BrdfTable& table, const std::string& source_name)
      : table_(table), source_(source_name) {}

  bool null() override { return scalar(Element{Element::Kind::null, 0.0, "null"}, "null", {}); }
  bool boolean(bool v) override {
    return scalar(Element{Element::Kind::other, 0.0, "boolean"}, "boolean", v ? "true" : "false");
  }
  bool number_integer(number_integer_t v) override { return number(static_cast<double>(v), v); }
  bool number_unsigned(number_unsigned_t v) override { return number(static_cast<double>(v), v); }
  bool number_float(number_float_t v, const string_t&) override { return number(v, v); }
  bool string(string_t& v) override {
    return scalar(Element{Element::Kind::other, 0.0, "string"}, "string", v);
  }
  bool binary(binary_t&) override {
    return scalar(Element{Element::Kind::other, 0.0, "binary"}, "binary", {});
  }

  bool start_object(std::size_t) override {
    switch (where_) {
      case Where::top:
        where_ = Where::root;
        return true;
      case Where::root:
        if (key_ == "metadata") {
          where_ = Where::metadata;
          return true;
        }
        throw samples_not_array("object");
      case Where::metadata:
        throw metadata_value("object");
      case Where::samples:
        throw row_not_array("object");
      case Where::row:
        throw nested("object");
      case Where::end:
        break;
    }
    return false;
  }
  bool end_object() override {
    if (where_ == Where::metadata) {
      where_ = Where::root;
      return true;
    }
    where_ = Where::end;
    if (!has_samples_) throw FormatError(source_ + ": missing the key \"samples\" (an array of rows)");
    return true;
  }
  bool start_array(std::size_t) override {
    switch (where_) {
      case Where::top:
        throw FormatError(source_ + ": expected a JSON object with a \"samples\" array, got array");
      case Where::root:
        if (key_ == "samples") {
          where_ = Where::samples;
          return true;
        }
        throw metadata_not_object("array");
      case Where::metadata:
        throw metadata_value("array");
      case Where::samples:
        where_ = Where::row;
        elements_ = 0;
        return true;
      case Where::row:
        throw nested("array");
      case Where::end:
        break;
    }
    return false;
  }
  bool end_array() override {
    if (where_ == Where::row) {
      end_row();
      where_ = Where::samples;
      return true;
    }
    // The samples array ends.
    if (table_.samples.empty()) {
      throw FormatError(source_ + ": \"samples\" must be a non-empty array of rows, got an empty array");
    }
    where_ = Where::root;
    return true;
  }
  bool key(string_t& k) override {
    if (where_ == Where::root) {
      if (k != "samples" && k != "metadata") {
        throw FormatError(source_ + ": unknown key \"" + excerpt(k) +
                          "\" (expected \"samples\" and optionally \"metadata\")");
      }
      bool& seen = k == "samples" ? has_samples_ : has_metadata_;
      if (seen) throw duplicate(k);
      seen = true;
      key_ = k;
      return true;
    }
    // metadata
    if (!metadata_keys_.insert(k).second) throw duplicate(k);
    key_ = k;
    return true;
  }
  bool parse_error(std::size_t position, const std::string&,
                   const nlohmann::detail::exception& e) override {
    // Why two words: a number beyond the double range (1e999) is out_of_range (id 406).
    if (e.id == 406) throw FormatError(source_ + ": invalid JSON: " + e.what());
    throw FormatError(source_ + ": invalid JSON at byte offset " + std::to_string(position) +
                      ": " + e.what());
  }

  std::size_t null_values() const { return null_values_; }
  std::size_t row_length() const { return row_length_; }

 private:
  enum class Where { top, root, metadata, samples, row, end };

  /// A number: its text only for metadata (as the value's JSON text), never per sample.
  template <typename T>
  bool number(double v, T original) {
    if (where_ == Where::metadata) {
      table_.metadata[key_] = json(original).dump();
      return true;
    }
    return scalar(Element{Element::Kind::number, v, "number"}, "number", {});
  }

  /// A scalar value where it arrived: metadata value, row element, or a misplaced one.
  bool scalar(const Element& element, const char* type, const std::string& text) {
    switch (where_) {
      case Where::top:
        throw FormatError(source_ + ": expected a JSON object with a \"samples\" array, got " + type);
      case Where::root:
        if (key_ == "samples") throw samples_not_array(type);
        throw metadata_not_object(type);
      case Where::metadata:
        if (element.kind == Element::Kind::null) throw metadata_value("null");
        table_.metadata[key_] = text;
        return true;
      case Where::samples:
        throw row_not_array(type);
      case Where::row:
        if (elements_ < row_.size()) row_[elements_] = element;
        ++elements_;
        return true;
      case Where::end:
        break;
    }
    return false;
  }

  FormatError duplicate(const std::string& k) const {
    return FormatError(source_ + ": duplicate key \"" + excerpt(k) +
                       "\" in an object (each key may appear once)");
  }
  FormatError samples_not_array(const std::string& type) const {
    return FormatError(source_ + ": \"samples\" must be a non-empty array of rows, got " + type);
  }
  FormatError metadata_not_object(const std::string& type) const {
    return FormatError(source_ + ": \"metadata\" must be an object, got " + type);
  }
  FormatError metadata_value(const std::string& type) const {
    return FormatError(source_ + ": metadata[\"" + excerpt(key_) +
                       "\"]: expected a string, number or boolean, got " + type);
  }
  FormatError row_not_array(const std::string& type) const {
    return FormatError(source_ + ": samples[" + std::to_string(table_.samples.size()) +
                       "]: expected an array of 5 or 7 numbers, got " + type);
  }
  /// An array or object inside a row: refused at once (nesting would only grow the parse).
  FormatError nested(const std::string& type) const {
    const std::size_t r = table_.samples.size();
    if (elements_ >= 7) return row_length_error(r, elements_ + 1);
    const std::size_t length = row_length_ ? row_length_ : 7;
    return FormatError(source_ + ": " + element_name(r, elements_, length) +
                       (elements_ < 4 ? ": expected a number of degrees, got " : ": expected a number or null, got ") +
                       type);
  }
  FormatError row_length_error(std::size_t r, std::size_t got) const {
    if (r == 0) {
      return FormatError(source_ +
                         ": samples[0]: expected 7 elements (theta_i, phi_i, "
                         "theta_o, phi_o, r, g, b) or 5 (..., value), got " +
                         std::to_string(got));
    }
    return FormatError(source_ + ": samples[" + std::to_string(r) + "]: expected " +
                       std::to_string(row_length_) + " elements like samples[0], got " +
                       std::to_string(got));
  }

  void end_row() {
    const std::size_t r = table_.samples.size();
    if (r == 0) {
      if (elements_ != 5 && elements_ != 7) throw row_length_error(0, elements_);
      row_length_ = elements_;
    } else if (elements_ != row_length_) {
      throw row_length_error(r, elements_);
    }
    const double nan = std::numeric_limits<double>::quiet_NaN();
    BrdfSample s;
    s.theta_i = degrees_to_radians(read_angle(row_[0], r, 0, row_length_, 0.0, 90.0, source_));
    s.phi_i = wrap_angle(
        degrees_to_radians(read_angle(row_[1], r, 1, row_length_, -360.0, 360.0, source_)));
    s.theta_o = degrees_to_radians(read_angle(row_[2], r, 2, row_length_, 0.0, 90.0, source_));
    s.phi_o = wrap_angle(
        degrees_to_radians(read_angle(row_[3], r, 3, row_length_, -360.0, 360.0, source_)));
    for (std::size_t c = 0; c + 4 < row_length_; ++c) {
      const Element& element = row_[4 + c];
      if (element.kind == Element::Kind::null) {
        ++null_values_;
        s.missing = true;
      } else if (element.kind == Element::Kind::number) {
        s.value[c] = element.value;
      } else {
        throw FormatError(source_ + ": " + element_name(r, 4 + c, row_length_) +
                          ": expected a number or null, got " + element.type_name);
      }
    }
    if (row_length_ == 5) s.value[1] = s.value[2] = s.value[0];
    // One null channel makes the whole sample missing: BrdfSample has one missing flag.
    if (s.missing) s.value = {nan, nan, nan};
    table_.samples.push_back(s);
  }

  BrdfTable& table_;
  const std::string& source_;
  Where where_ = Where::top;
  std::string key_;  ///< the key of the value being read (root or metadata)
  bool has_samples_ = false, has_metadata_ = false;
  std::unordered_set<std::string> metadata_keys_;
  std::array<Element, 7> row_{};
  std::size_t elements_ = 0;
  std::size_t row_length_ = 0;
  std::size_t null_values_ = 0;
};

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
  BrdfTable table;
  TableSax reader(table, source_name);
  if (!json::sax_parse(data.begin(), data.end(), &reader)) {
    throw FormatError(source_name + ": invalid JSON: the parse stopped early");
  }
  table.channel_count = reader.row_length() == 5 ? 1 : 3;
  grid_if_regular(table);
  table.metadata["source_format"] = "json";
  table.metadata["source_file"] = source_name;
  table.metadata["source_nan_count"] = std::to_string(reader.null_values());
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
