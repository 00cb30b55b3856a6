// Regression tests for hostile table uploads found by the fuzzers and the hostile HTTP tests
// (issue 7). Each input once escaped the readers as something other than a FormatError, which
// the service turns into a 500 instead of a 400.
#include <catch2/catch.hpp>

#include <string>

#include <cstring>

#include "formats/utia_format.h"
#include "json/table_io.h"
#include "math/errors.h"

using namespace brdfmap;

namespace {

BrdfTable read_as(const std::string& bytes, TableFormat format) {
  ReadOptions options;
  options.format = format;
  return read_table(bytes, "regression", options);
}

}  // namespace

TEST_CASE("regression: a JSON number too large for a double is a FormatError", "[hostile][reader]") {
  // nlohmann::json throws out_of_range (not parse_error) for 1e999.
  REQUIRE_THROWS_AS(read_as("{\"samples\": [[1e999, 0, 0, 0, 1, 1, 1]]}", TableFormat::json), FormatError);
  REQUIRE_THROWS_AS(read_as("{\"samples\": [[0, 0, 0, 0, -1e400, 1, 1]]}", TableFormat::json), FormatError);
  REQUIRE_THROWS_AS(read_table("{\"samples\": [[0, 0, 0, 0, 1e309, 1, 1]]}", "regression"), FormatError);
}

TEST_CASE("regression: a finite UTIA value that decodes to infinity is a FormatError",
          "[hostile][reader]") {
  // fuzz_utia: a stored 1e300 is finite, but sRGB decoding raises it to the power 2.4.
  std::string bytes(kUtiaFileBytes, '\0');
  const double huge = -1e300;
  std::memcpy(&bytes[80], &huge, 8);
  REQUIRE_NOTHROW(read_utia_table(bytes, "regression.bin", UtiaEncoding::linear));
  REQUIRE_THROWS_AS(read_utia_table(bytes, "regression.bin", UtiaEncoding::srgb), FormatError);
  REQUIRE_THROWS_AS(read_utia_table(bytes, "regression.bin", UtiaEncoding::utia_scaled), FormatError);
}
