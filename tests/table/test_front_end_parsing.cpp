// The parsers both front ends share: option numbers, light specifications, direction lists,
// and core's format dispatch without the JSON layer.
#include <catch2/catch.hpp>

#include "formats/direction_csv.h"
#include "formats/number_text.h"
#include "formats/read_any_table.h"
#include "json/front_end_defaults.h"
#include "json/light_spec.h"
#include "json/table_io.h"
#include "math/errors.h"

using namespace brdfmap;
using Catch::Matchers::Contains;

TEST_CASE("option numbers: one integer parser and one real parser", "[formats]") {
  CHECK(parse_integer("16") == 16);
  CHECK(parse_integer("+16") == 16);
  CHECK(parse_integer("-3") == -3);
  CHECK_FALSE(parse_integer("16.0"));
  CHECK_FALSE(parse_integer("1e2"));
  CHECK_FALSE(parse_integer(" 16"));
  CHECK_FALSE(parse_integer("2000000000"));
  CHECK_FALSE(parse_integer(""));
  CHECK(parse_real("16.0") == 16.0);
  CHECK(parse_real("+2.5") == 2.5);
  CHECK(parse_real("1e-3") == 1e-3);
  CHECK_FALSE(parse_real("nan"));
  CHECK_FALSE(parse_real("inf"));
  CHECK_FALSE(parse_real("1e999"));
  CHECK_FALSE(parse_real("2 "));
  CHECK_FALSE(parse_real("0x10"));
}

TEST_CASE("light specifications: pi radiance by default, 2, 5 or 6 numbers", "[formats]") {
  const DirectionalLight plain = parse_light_spec("0,0", 1.0);
  CHECK(plain.radiance[0] == kPi);
  CHECK(plain.radiance[2] == kDefaultLightRadiance);
  CHECK(plain.solid_angle == 1.0);
  const DirectionalLight full = parse_light_spec(" 30 , 90,1,0.5,0.25,2", 1.0);
  CHECK(full.radiance[1] == 0.5);
  CHECK(full.solid_angle == 2.0);
  CHECK(parse_light_spec("10,0,1,1,1", 0.5).solid_angle == 0.5);
  CHECK_THROWS_AS(parse_light_spec("10", 1.0), InvalidArgument);
  CHECK_THROWS_AS(parse_light_spec("10,0,1", 1.0), InvalidArgument);
  CHECK_THROWS_WITH(parse_light_spec("10,abc", 1.0), Contains("'abc' is not a number"));
  CHECK_THROWS_AS(parse_light_spec("200,0", 1.0), InvalidArgument);
}

TEST_CASE("direction lists: comments, any-case header, errors name the line", "[formats]") {
  const auto d = parse_direction_csv("# pairs\nTheta_i, phi_i ,theta_o,phi_o\n\n30,0,30,180 # a\n", "x");
  REQUIRE(d.size() == 1);
  CHECK(d[0][3] == 180.0);
  CHECK_THROWS_WITH(parse_direction_csv("theta_i,phi_i,theta_o,phi_o\n1,2,3\n", "x"),
                    Contains("x:2:") && Contains("expected 4 values"));
  CHECK_THROWS_WITH(parse_direction_csv("theta_i,phi_i,theta_o,phi_o\n91,0,0,0\n", "x"),
                    Contains("[0, 90]"));
  CHECK_THROWS_AS(parse_direction_csv("", "x"), FormatError);
  CHECK_THROWS_AS(parse_direction_csv("theta_i,phi_i,theta_o,phi_o\n1,0,1,0\n2,0,2,0\n", "x", 1),
                  TooManyDirections);
  CHECK(write_direction_values_csv(d, {Rgb{0.5, 0.25, 1.0}}) ==
        "theta_i,phi_i,theta_o,phi_o,r,g,b\n30,0,30,180,0.5,0.25,1\n");
  // A table file's directions: its first four columns, the values (nan for a missing sample) ignored;
  // every row still has the header's column count.
  const auto table = parse_direction_csv("theta_i,phi_i,theta_o,phi_o,r,g,b\n30,0,30,180,0.1,nan,0.3\n40,0,20,90,1,1,1\n", "t");
  REQUIRE(table.size() == 2);
  CHECK(table[1][0] == 40.0);
  CHECK(table[1][3] == 90.0);
  CHECK_THROWS_WITH(parse_direction_csv("theta_i,phi_i,theta_o,phi_o,r,g,b\n30,0,30,180\n", "t"),
                    Contains("t:2:") && Contains("expected 7 values"));
  CHECK_THROWS_WITH(parse_direction_csv("theta_o,phi_o,theta_i,phi_i\n30,0,30,180\n", "t"),
                    Contains("expected the header theta_i,phi_i,theta_o,phi_o"));
  CHECK_THROWS_AS(parse_direction_csv("theta_i,phi_i,theta_o,phi_ox\n30,0,30,180\n", "t"), FormatError);
}

TEST_CASE("core format dispatch reads every format but JSON on its own", "[formats]") {
  const std::string csv = "theta_i,phi_i,theta_o,phi_o,r,g,b\n0,0,10,0,0.1,0.2,0.3\n";
  CHECK(read_any_table(csv, "x").size() == 1);
  const std::string json = R"({"samples": [[0, 0, 10, 0, 0.1, 0.2, 0.3]]})";
  CHECK_THROWS_AS(read_any_table(json, "x"), InvalidArgument);
  CHECK(read_table(json, "x").size() == 1);  // the JSON layer plugs its reader in
}
