#include "formats/number_text.h"

#include <charconv>
#include <cmath>
#include <limits>
#include <system_error>

#include "math/conventions.h"

namespace brdfmap {

std::string format_shortest(double value) {
  if (std::isnan(value)) return "nan";
  if (std::isinf(value)) return value > 0 ? "inf" : "-inf";
  char buffer[64];
  const auto result = std::to_chars(buffer, buffer + sizeof(buffer), value);
  return std::string(buffer, result.ptr);
}

void append_shortest(std::string& out, double value) {
  if (!std::isfinite(value)) {
    out += format_shortest(value);
    return;
  }
  char buffer[64];
  const auto result = std::to_chars(buffer, buffer + sizeof(buffer), value);
  out.append(buffer, result.ptr);
}

namespace {

std::optional<double> parse_exact(const char* first, const char* last) {
  double value = 0.0;
  const auto result = std::from_chars(first, last, value);
  if (result.ec != std::errc() || result.ptr != last) return std::nullopt;
  return value;
}

}  // namespace

double exact_degrees(double radians) {
  const double approximate = radians_to_degrees(radians);
  // Non-finite angles never reach a writer (readers reject them); keep the guard for safety.
  if (!std::isfinite(approximate)) return approximate;
  char buffer[64];
  for (int precision = 1; precision <= 17; ++precision) {
    const auto result = std::to_chars(buffer, buffer + sizeof(buffer), approximate,
                                      std::chars_format::general, precision);
    const auto candidate = parse_exact(buffer, result.ptr);
    if (candidate && degrees_to_radians(*candidate) == radians) return *candidate;
  }
  // radians_to_degrees may land one or two ulps away from the double that maps back exactly.
  double below = approximate, above = approximate;
  for (int step = 0; step < 4; ++step) {
    below = std::nextafter(below, -std::numeric_limits<double>::infinity());
    above = std::nextafter(above, std::numeric_limits<double>::infinity());
    if (degrees_to_radians(below) == radians) return below;
    if (degrees_to_radians(above) == radians) return above;
  }
  return approximate;
}

std::string_view trim(std::string_view text) {
  std::size_t begin = 0, end = text.size();
  while (begin < end && (text[begin] == ' ' || text[begin] == '\t' || text[begin] == '\r')) ++begin;
  while (end > begin && (text[end - 1] == ' ' || text[end - 1] == '\t' || text[end - 1] == '\r'))
    --end;
  return text.substr(begin, end - begin);
}

std::optional<double> parse_real(std::string_view text) {
  if (text.empty() || text != trim(text)) return std::nullopt;
  const ParsedNumber parsed = parse_number_field(text);
  if (!parsed.ok || parsed.is_nan) return std::nullopt;
  return parsed.value;
}

std::optional<int> parse_integer(std::string_view text) {
  std::string_view digits = text;
  if (!digits.empty() && digits[0] == '+') digits.remove_prefix(1);
  if (digits.empty() || digits[0] == '+') return std::nullopt;
  long long value = 0;
  const auto [end, error] = std::from_chars(digits.data(), digits.data() + digits.size(), value);
  if (error != std::errc() || end != digits.data() + digits.size()) return std::nullopt;
  if (value < -1000000000LL || value > 1000000000LL) return std::nullopt;
  return static_cast<int>(value);
}

ParsedNumber parse_number_field(std::string_view text) {
  ParsedNumber parsed;
  const std::string_view field = trim(text);
  if (field.empty()) return parsed;
  if (field.size() == 3 && (field[0] == 'n' || field[0] == 'N') &&
      (field[1] == 'a' || field[1] == 'A') && (field[2] == 'n' || field[2] == 'N')) {
    parsed.ok = true;
    parsed.is_nan = true;
    parsed.value = std::numeric_limits<double>::quiet_NaN();
    return parsed;
  }
  // from_chars does not accept a leading '+', which some instruments write.
  std::string_view digits = field;
  if (digits[0] == '+') {
    digits.remove_prefix(1);
    // "+" alone or "+-1" is not a number.
    if (digits.empty() || digits[0] == '-') return parsed;
  }
  const auto value = parse_exact(digits.data(), digits.data() + digits.size());
  // from_chars accepts "inf", "infinity" and "nan(...)": measurements are finite or missing.
  if (!value || !std::isfinite(*value)) return parsed;
  parsed.ok = true;
  parsed.value = *value;
  return parsed;
}

std::vector<std::string_view> split_fields(std::string_view text, char separator) {
  std::vector<std::string_view> fields;
  std::size_t start = 0;
  while (true) {
    const std::size_t pos = text.find(separator, start);
    if (pos == std::string_view::npos) {
      fields.push_back(text.substr(start));
      return fields;
    }
    fields.push_back(text.substr(start, pos - start));
    start = pos + 1;
  }
}

std::size_t split_fields_into(std::string_view text, char separator, std::string_view* fields,
                              std::size_t capacity) {
  std::size_t count = 0, start = 0;
  while (true) {
    const std::size_t pos = text.find(separator, start);
    const std::size_t end = pos == std::string_view::npos ? text.size() : pos;
    if (count < capacity) fields[count] = text.substr(start, end - start);
    ++count;
    if (pos == std::string_view::npos) return count;
    start = pos + 1;
  }
}

std::string_view skip_byte_order_mark(std::string_view text) {
  if (text.size() >= 3 && text.compare(0, 3, "\xEF\xBB\xBF") == 0) text.remove_prefix(3);
  return text;
}

std::string excerpt(std::string_view text, std::size_t limit) {
  if (text.size() <= limit) return std::string(text);
  return std::string(text.substr(0, limit)) + "...";
}

std::optional<std::string_view> LineReader::next() {
  if (position_ >= data_.size()) return std::nullopt;
  std::size_t end = data_.find('\n', position_);
  terminated_ = end != std::string_view::npos;
  if (!terminated_) end = data_.size();
  std::string_view line = data_.substr(position_, end - position_);
  if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
  position_ = end + 1;
  ++line_number_;
  return line;
}

}  // namespace brdfmap
