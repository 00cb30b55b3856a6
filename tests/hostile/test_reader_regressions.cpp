// Regression tests for hostile table uploads found by the fuzzers and the hostile HTTP tests
// (issue 7). Each input once escaped the readers as something other than a FormatError, which
// the service turns into a 500 instead of a 400.
#include <catch2/catch.hpp>

#include <string>
#include <vector>

#include <chrono>
#include <cstring>

#include "formats/rgl_format.h"
#include "formats/utia_format.h"
#include "json/table_io.h"
#include "math/errors.h"
#include "table/rgl_test_file.h"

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

TEST_CASE("regression: a JSON body that cannot be a table is refused at the event that shows it",
          "[hostile][reader]") {
  using Catch::Matchers::Contains;
  // 8 MiB of '[': the document tree of such a body took ~75 times its size; the streaming
  // reader stops at the first '[' (not an object).
  const std::string brackets(8u << 20, '[');
  CHECK_THROWS_WITH(read_as(brackets, TableFormat::json),
                    Contains("expected a JSON object") && Contains("got array"));
  // Deep nesting inside a row: refused at the first nested '[' rather than after the parse.
  const std::string nested = "{\"samples\": [[" + std::string(4u << 20, '[');
  CHECK_THROWS_WITH(read_as(nested, TableFormat::json), Contains("samples[0][0]") && Contains("got array"));
  // An unknown key is refused before the value after it is parsed (here: never closed).
  CHECK_THROWS_WITH(read_as("{\"x\": [" + std::string(1u << 20, '['), TableFormat::json),
                    Contains("unknown key \"x\""));
}

TEST_CASE("regression: duplicate metadata keys are found in linear time", "[hostile][reader]") {
  using Catch::Matchers::Contains;
  // 200,000 distinct keys and then one repeated: the list search of each new key took
  // 0.2 s for 10,000 keys and grew with their square (80,000 keys: 9.1 s; 200,000: ~60 s).
  std::string text = "{\"samples\": [[0, 0, 0, 0, 1, 1, 1]], \"metadata\": {";
  for (int i = 0; i < 200000; ++i) text += "\"k" + std::to_string(i) + "\": 1, ";
  const auto t0 = std::chrono::steady_clock::now();
  CHECK_THROWS_WITH(read_as(text + "\"k7\": 2}}", TableFormat::json), Contains("duplicate key \"k7\""));
  const BrdfTable t = read_as(text + "\"last\": true}}", TableFormat::json);
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  CHECK(t.metadata.at("k199999") == "1");
  CHECK(t.metadata.at("last") == "true");
  // A bound on the growth, not a speed goal: linear takes well under a second here.
  CHECK(seconds < 10.0);
}

TEST_CASE("regression: an RGL file whose decoded value leaves the double range is a FormatError",
          "[hostile][reader]") {
  // fuzz_rgl's small valid file with one byte patched (the finding: 'r' then '`', i.e. byte 0x60
  // written at offset 0x72 modulo the file's size): each field stays finite, the decoded value
  // ndf / (4 sigma) x value / cos theta_o does not, and once reached the fitter as observed.
  std::string file = test::RglTestFile("fuzz").bytes();
  REQUIRE_NOTHROW(read_rgl_table(file, "valid.bsdf"));
  file[0x72 % file.size()] = '\x60';
  REQUIRE_THROWS_AS(read_rgl_table(file, "patched.bsdf"), FormatError);
}
