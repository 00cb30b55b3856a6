// Regression tests for hostile table uploads found by the fuzzers and the hostile HTTP tests
// (issue 7). Each input once escaped the readers as something other than a FormatError, which
// the service turns into a 500 instead of a 400.
#include <catch2/catch.hpp>

#include <string>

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
