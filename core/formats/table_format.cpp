#include "formats/table_format.h"

#include <algorithm>
#include <cctype>
#include <cstdint>
#include <cstring>

#include "formats/little_endian.h"
#include "formats/number_text.h"
#include "formats/pointer_file.h"
#include "formats/tensor_file.h"
#include "math/errors.h"

namespace brdfmap {
namespace {

constexpr std::size_t kUtiaBytes = 1990656;

std::string lower(std::string_view text) {
  std::string out(text);
  std::transform(out.begin(), out.end(), out.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return out;
}

/// True when the first 512 bytes are printable ASCII or whitespace (UTF-8 multi-byte
/// characters are allowed too: bytes >= 0x80).
bool looks_like_text(std::string_view data) {
  const std::size_t n = std::min<std::size_t>(data.size(), 512);
  for (std::size_t i = 0; i < n; ++i) {
    const unsigned char c = static_cast<unsigned char>(data[i]);
    const bool text = (c >= 0x20 && c != 0x7f) || c == '\t' || c == '\n' || c == '\r';
    if (!text) return false;
  }
  return true;
}

/// True when the leading text looks like an ASTM header (a NUM_POINTS or VARS key line
/// before the first data row; blank lines may separate header lines, as instruments write them).
bool looks_like_astm(std::string_view data) {
  LineReader lines(data.substr(0, std::min<std::size_t>(data.size(), 65536)));
  while (auto line = lines.next()) {
    const std::string_view text = trim(*line);
    if (text.empty() || text[0] == '#') continue;
    const char c = text[0];
    // A line that starts like a number is the first data row: the header is over.
    if (std::isdigit(static_cast<unsigned char>(c)) || c == '-' || c == '+' || c == '.') {
      return false;
    }
    const std::size_t end = text.find_first_of(" \t");
    const std::string_view key = text.substr(0, end);
    if (key == "NUM_POINTS" || key == "VARS") return true;
  }
  return false;
}

bool looks_like_csv(std::string_view data) {
  LineReader lines(data.substr(0, std::min<std::size_t>(data.size(), 65536)));
  while (auto line = lines.next()) {
    const std::string_view text = trim(*line);
    if (text.empty() || text[0] == '#') continue;
    return text.compare(0, 7, "theta_i") == 0;
  }
  return false;
}

}  // namespace

std::string to_string(TableFormat format) {
  switch (format) {
    case TableFormat::csv:
      return "csv";
    case TableFormat::json:
      return "json";
    case TableFormat::utia:
      return "utia";
    case TableFormat::merl:
      return "merl";
    case TableFormat::astm:
      return "astm";
    case TableFormat::rgl:
      return "rgl";
  }
  return "unknown";
}

TableFormat parse_table_format(std::string_view name) {
  const std::string key = lower(name);
  if (key == "csv") return TableFormat::csv;
  if (key == "json") return TableFormat::json;
  if (key == "utia" || key == "bin") return TableFormat::utia;
  if (key == "merl" || key == "binary") return TableFormat::merl;
  if (key == "astm") return TableFormat::astm;
  if (key == "rgl" || key == "bsdf") return TableFormat::rgl;
  throw InvalidArgument("unknown table format '" + std::string(name) +
                        "' (expected one of csv, json, utia, merl, astm, rgl)");
}

std::optional<TableFormat> format_from_extension(std::string_view path) {
  const std::size_t slash = path.find_last_of('/');
  const std::size_t dot = path.find_last_of('.');
  if (dot == std::string_view::npos || (slash != std::string_view::npos && dot < slash)) {
    return std::nullopt;
  }
  const std::string extension = lower(path.substr(dot + 1));
  if (extension == "csv") return TableFormat::csv;
  if (extension == "json") return TableFormat::json;
  if (extension == "bin") return TableFormat::utia;
  if (extension == "binary") return TableFormat::merl;
  if (extension == "astm") return TableFormat::astm;
  if (extension == "bsdf") return TableFormat::rgl;
  return std::nullopt;
}

TableFormat detect_table_format(std::string_view data, const std::string& source_name) {
  if (data.empty()) throw FormatError(source_name + ": empty input (0 bytes), not a BRDF table");
  reject_pointer_file(data, source_name);
  if (is_tensor_file(data)) return TableFormat::rgl;
  // Text formats are recognised first, but only when the leading bytes are text: a CSV that
  // happens to be 1,990,656 bytes long is still a CSV, and a float64 array is never all text.
  if (looks_like_text(data)) {
    const std::string_view text = skip_byte_order_mark(data);
    const std::size_t first = text.find_first_not_of(" \t\r\n");
    if (first != std::string_view::npos && text[first] == '{') return TableFormat::json;
    if (looks_like_astm(data)) return TableFormat::astm;
    if (looks_like_csv(data)) return TableFormat::csv;
  }
  if (data.size() == kUtiaBytes) return TableFormat::utia;
  if (data.size() >= 12 && read_int32_le(data.data()) == 90 &&
      read_int32_le(data.data() + 4) == 90 && read_int32_le(data.data() + 8) == 180) {
    return TableFormat::merl;
  }
  if (const auto by_extension = format_from_extension(source_name)) return *by_extension;
  throw FormatError(source_name + ": cannot recognise the table format from " +
                    std::to_string(data.size()) +
                    " bytes: expected exactly 1990656 bytes (utia), an int32 header 90 90 180 "
                    "(merl), a leading '{' (json), a NUM_POINTS or VARS header line (astm), "
                    "a header line theta_i,phi_i,theta_o,phi_o,... (csv) or the bytes "
                    "\"tensor_file\" (rgl); name the format");
}

}  // namespace brdfmap
