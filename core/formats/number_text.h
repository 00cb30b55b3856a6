// Exact number <-> text conversions shared by the text table formats (CSV, ASTM, JSON).
// Parsing and printing use std::from_chars / std::to_chars: locale-independent, and printing
// produces the shortest text that parses back to the same double, so text round trips are
// bit-exact.
#pragma once

#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace brdfmap {

/// Shortest decimal text that parses back to exactly `value` ("nan" for NaN, "inf"/"-inf").
std::string format_shortest(double value);

/// Appends format_shortest(value) to `out` without a temporary string (the table writers call
/// it once per value).
void append_shortest(std::string& out, double value);

/// The degrees value to print for an angle stored in radians, chosen so that
/// degrees_to_radians(result) == radians exactly whenever such a double exists (always the
/// case for angles that were read from degrees), and the shortest such decimal (so the UTIA
/// angle 7.5 deg prints as "7.5", not "7.500000000000001"). Otherwise radians_to_degrees.
double exact_degrees(double radians);

/// Result of parse_number_field: the value, or the reason it is not a number.
struct ParsedNumber {
  double value = 0.0;
  bool ok = false;
  bool is_nan = false;  ///< the field was "nan" (any case); value is NaN
};

/// Parses one numeric field after trimming spaces and tabs. Accepts decimal and exponent
/// forms and "nan" (case-insensitive, reported through is_nan); rejects empty text, trailing
/// characters, infinities and out-of-range values (ok == false).
ParsedNumber parse_number_field(std::string_view text);

/// The real-number parser of option values (command line and query strings alike): the whole
/// of `text`, without surrounding space, in decimal or exponent form with an optional sign.
/// std::nullopt when it is not such a number, or not finite ("nan", "inf", 1e999).
std::optional<double> parse_real(std::string_view text);

/// The integer parser of option values: an optional sign and decimal digits only ("16.0" and
/// "1e2" are not integers), within [-1e9, 1e9]; std::nullopt otherwise.
std::optional<int> parse_integer(std::string_view text);

/// Removes leading and trailing spaces, tabs and carriage returns.
std::string_view trim(std::string_view text);

/// Splits on `separator` (no quoting); an empty text gives one empty field.
std::vector<std::string_view> split_fields(std::string_view text, char separator);

/// split_fields into a caller's array, without allocating: stores the first `capacity` fields
/// in `fields` and returns how many fields `text` has (which may be more than `capacity`).
std::size_t split_fields_into(std::string_view text, char separator, std::string_view* fields,
                              std::size_t capacity);

/// `text` without a leading UTF-8 byte-order mark (EF BB BF), if it has one.
std::string_view skip_byte_order_mark(std::string_view text);

/// At most `limit` characters of `text`, with "..." when cut, for error messages.
std::string excerpt(std::string_view text, std::size_t limit = 40);

/// Reads text line by line with 1-based line numbers; handles \n and \r\n and skips a
/// leading UTF-8 byte-order mark (spreadsheets write one).
class LineReader {
 public:
  explicit LineReader(std::string_view data) : data_(skip_byte_order_mark(data)) {}
  /// Next line without its terminator, or std::nullopt at the end.
  std::optional<std::string_view> next();
  /// 1-based number of the line last returned by next().
  std::size_t line_number() const { return line_number_; }
  /// False when the line last returned by next() is the last of the text and ends without a
  /// line end (a file that was cut, or one written without a final newline).
  bool line_terminated() const { return terminated_; }

 private:
  std::string_view data_;
  std::size_t position_ = 0;
  std::size_t line_number_ = 0;
  bool terminated_ = true;
};

}  // namespace brdfmap
