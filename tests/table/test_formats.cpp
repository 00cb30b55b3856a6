// Table formats: round trips, hand-written files, rejection of bad input, format detection.
#include <algorithm>
#include <catch2/catch.hpp>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <string>
#include <tuple>

#include "formats/astm_format.h"
#include "formats/csv_format.h"
#include "formats/file_bytes.h"
#include "formats/merl_format.h"
#include "formats/table_format.h"
#include "formats/utia_format.h"
#include "json/table_io.h"
#include "json/table_json.h"
#include "math/errors.h"
#include "synth/analytic_brdfs.h"
#include "synth/sample_table.h"
#include "table/table_grid.h"

using namespace brdfmap;
using Catch::Contains;

namespace {

const std::string kData = BRDFMAP_TEST_DATA_DIR "/table/";

/// A synthetic table with missing samples, noise and negatives (UTIA grid by default).
BrdfTable make_noisy_table(const SynthGrid& grid) {
  GgxParameters p;
  p.alpha_x = 0.25;
  p.alpha_y = 0.1;
  p.r0 = {0.9, 0.6, 0.3};
  p.rho_d = {0.001, 0.001, 0.001};  // dark enough for the additive noise to give negatives
  const AnisotropicGgx ggx(p);
  MissingMask mask;
  mask.azimuth_gaps.push_back({100.0, 130.0, GapTarget::incident});
  mask.dropout_fraction = 0.05;
  NoiseOptions noise;
  noise.relative_sigma = 0.03;
  noise.additive_sigma = 0.002;
  return sample_table(ggx, grid, mask, noise, 11);
}

/// The UTIA-shaped noisy table, computed once (sections and test cases re-run their set-up).
const BrdfTable& noisy_utia_table() {
  static const BrdfTable table = make_noisy_table(SynthGrid::utia());
  return table;
}

bool same_bits(double a, double b) { return std::memcmp(&a, &b, sizeof(double)) == 0; }

/// Bit-exact comparison of two tables' samples, grid and channel count.
void require_identical(const BrdfTable& a, const BrdfTable& b) {
  REQUIRE(a.channel_count == b.channel_count);
  REQUIRE(a.size() == b.size());
  REQUIRE(a.grid.has_value() == b.grid.has_value());
  if (a.grid) {
    CHECK(a.grid->theta_i == b.grid->theta_i);
    CHECK(a.grid->phi_i == b.grid->phi_i);
    CHECK(a.grid->theta_o == b.grid->theta_o);
    CHECK(a.grid->phi_o == b.grid->phi_o);
  }
  std::size_t mismatches = 0;
  for (std::size_t i = 0; i < a.size(); ++i) {
    const BrdfSample& x = a.samples[i];
    const BrdfSample& y = b.samples[i];
    bool same = x.missing == y.missing && same_bits(x.theta_i, y.theta_i) &&
                same_bits(x.phi_i, y.phi_i) && same_bits(x.theta_o, y.theta_o) &&
                same_bits(x.phi_o, y.phi_o);
    if (!x.missing) {
      for (int c = 0; c < 3; ++c) same = same && same_bits(x.value[c], y.value[c]);
    }
    if (!same) ++mismatches;
  }
  CHECK(mismatches == 0);
}

void set_float64(std::string& bytes, std::size_t offset, double value) {
  std::uint64_t bits = 0;
  std::memcpy(&bits, &value, 8);
  for (int b = 0; b < 8; ++b)
    bytes[offset + static_cast<std::size_t>(b)] = static_cast<char>((bits >> (8 * b)) & 0xff);
}

/// A copy of `bytes` with one little-endian float64 replaced.
std::string put_float64(std::string bytes, std::size_t offset, double value) {
  set_float64(bytes, offset, value);
  return bytes;
}

}  // namespace

// ------------------------------------------------------------------------------ round trips

TEST_CASE("CSV JSON and UTIA round trips are bit-exact on a noisy UTIA-shaped table") {
  const BrdfTable& table = noisy_utia_table();
  REQUIRE(table.missing_count() > 0);
  SECTION("csv") { require_identical(table, read_csv_table(write_csv_table(table), "rt.csv")); }
  SECTION("json") {
    // A 4x coarser phi grid keeps the (slow in debug builds) JSON parse short.
    const BrdfTable coarse = make_noisy_table(SynthGrid::regular(15.0, 75.0, 15.0));
    require_identical(coarse, read_json_table(write_json_table(coarse), "rt.json"));
  }
  SECTION("utia linear, table -> bytes -> table -> bytes") {
    const std::string bytes = write_utia_table(table);
    CHECK(bytes.size() == kUtiaFileBytes);
    const BrdfTable back = read_utia_table(bytes, "rt.bin");
    require_identical(table, back);
    CHECK(write_utia_table(back) == bytes);
    CHECK(back.metadata.at("encoding") == "linear");
    CHECK(std::stoul(back.metadata.at("negative_count")) > 0);
  }
  SECTION("utia srgb and utia_scaled invert within a few ulps") {
    for (UtiaEncoding encoding : {UtiaEncoding::srgb, UtiaEncoding::utia_scaled}) {
      const BrdfTable back = read_utia_table(write_utia_table(table, encoding), "rt.bin", encoding);
      REQUIRE(back.size() == table.size());
      for (std::size_t i = 0; i < table.size(); ++i) {
        REQUIRE(back.samples[i].missing == table.samples[i].missing);
        if (table.samples[i].missing) continue;
        for (int c = 0; c < 3; ++c) {
          CHECK(back.samples[i].value[c] ==
                Approx(table.samples[i].value[c]).epsilon(1e-13).margin(1e-300));
        }
      }
    }
  }
  SECTION("astm keeps the observed samples bit for bit") {
    // The observed rows still lie on a grid, so the reader grids them again (with the
    // azimuth gap's phi_i columns absent); compare the observed samples as sorted lists.
    const BrdfTable coarse = make_noisy_table(SynthGrid::regular(15.0, 75.0, 15.0));
    const BrdfTable back = read_astm_table(write_astm_table(coarse), "rt.astm");
    CHECK(back.grid);
    CHECK(back.observed_count() == coarse.observed_count());
    BrdfTable observed_a, observed_b;
    for (const auto& s : coarse.samples)
      if (!s.missing) observed_a.samples.push_back(s);
    for (const auto& s : back.samples)
      if (!s.missing) observed_b.samples.push_back(s);
    auto key = [](const BrdfSample& x, const BrdfSample& y) {
      return std::tie(x.theta_i, x.phi_i, x.theta_o, x.phi_o) <
             std::tie(y.theta_i, y.phi_i, y.theta_o, y.phi_o);
    };
    std::sort(observed_a.samples.begin(), observed_a.samples.end(), key);
    std::sort(observed_b.samples.begin(), observed_b.samples.end(), key);
    require_identical(observed_a, observed_b);
  }
}

TEST_CASE("scattered and one-channel tables round trip through CSV JSON and ASTM") {
  const Lambert lambert({0.2, 0.4, 0.6});
  BrdfTable scattered = sample_table(
      lambert,
      SynthGrid::scattered({{0.1, 0.2, 0.3, 0.4}, {1.2, 6.0, 0.01, 3.3}, {0.0, 0.0, 1.5, 5.5}}));
  scattered.samples[1].value = {1.0 / 3.0, -1e-300, 123456789.123};
  SECTION("rgb") {
    require_identical(scattered, read_csv_table(write_csv_table(scattered), "s.csv"));
    require_identical(scattered, read_json_table(write_json_table(scattered), "s.json"));
    require_identical(scattered, read_astm_table(write_astm_table(scattered), "s.astm"));
  }
  SECTION("one channel") {
    BrdfTable mono = scattered;
    mono.channel_count = 1;
    for (BrdfSample& s : mono.samples) s.value[1] = s.value[2] = s.value[0];
    require_identical(mono, read_csv_table(write_csv_table(mono), "m.csv"));
    require_identical(mono, read_json_table(write_json_table(mono), "m.json"));
    require_identical(mono, read_astm_table(write_astm_table(mono), "m.astm"));
  }
  SECTION("write_table dispatch and UTIA shape check") {
    CHECK_THROWS_AS(write_table(scattered, TableFormat::utia), InvalidArgument);
    CHECK_THROWS_WITH(write_table(scattered, TableFormat::utia), Contains("scattered"));
    CHECK_THROWS_AS(write_table(scattered, TableFormat::merl), InvalidArgument);
    require_identical(scattered, read_table(write_table(scattered, TableFormat::json), "x"));
  }
  SECTION("metadata that is not UTF-8 does not stop the JSON writer") {
    BrdfTable latin1 = scattered;
    latin1.metadata["material"] = "alumin\xedum";
    const BrdfTable back = read_json_table(write_json_table(latin1), "x.json");
    CHECK(back.metadata.count("material") == 1);
  }
}

// ------------------------------------------------------------------------- hand-written files

TEST_CASE("the hand-written CSV parses to the values it holds") {
  const BrdfTable t = read_table_file(kData + "tiny.csv");
  CHECK(t.metadata.at("source_format") == "csv");
  REQUIRE(t.size() == 4);
  CHECK_FALSE(t.grid);
  CHECK(t.channel_count == 3);
  CHECK(t.samples[0].value == Rgb{0.5, 0.25, 0.125});
  CHECK(t.samples[1].theta_i == degrees_to_radians(30.0));
  CHECK(t.samples[1].phi_i == Approx(degrees_to_radians(270.0)));
  CHECK(t.samples[1].phi_o == 0.0);
  CHECK(t.samples[1].value[2] == 0.3);
  CHECK(t.samples[2].missing);
  CHECK(std::isnan(t.samples[2].value[0]));
  CHECK(t.samples[3].value[0] == -0.002);
  CHECK(t.observed_count() == 3);
  CHECK(t.metadata.at("source_nan_count") == "3");
}

TEST_CASE("a one-channel CSV on a grid is ordered by the grid and absent rows are missing") {
  const BrdfTable t = read_csv_table_file(kData + "tiny_mono.csv");
  REQUIRE(t.grid);
  CHECK(t.channel_count == 1);
  CHECK(t.grid->theta_i.size() == 2);
  CHECK(t.grid->phi_i.size() == 2);
  REQUIRE(t.size() == 4);
  CHECK(t.samples[0].value[0] == 0.5);   // (0, 0)
  CHECK(t.samples[1].value[0] == 0.25);  // (0, 180)
  CHECK(t.samples[2].value[0] == 0.75);  // (15, 0)
  CHECK(t.samples[2].value[2] == 0.75);
  CHECK(t.samples[3].missing);  // (15, 180) was absent
  CHECK(t.samples[3].phi_i == degrees_to_radians(180.0));
}

TEST_CASE("the hand-written ASTM file parses to the values it holds") {
  const BrdfTable t = read_table_file(kData + "tiny.astm");
  CHECK(t.metadata.at("source_format") == "astm");
  CHECK(t.metadata.at("astm.SAMPLE_NAME") == "painted aluminium");
  CHECK(t.metadata.at("astm.NUM_POINTS") == "3");
  REQUIRE(t.size() == 3);
  CHECK(t.channel_count == 3);
  CHECK(t.samples[0].theta_o == 0.5235987755982988);
  CHECK(t.samples[0].value == Rgb{0.31, 0.32, 0.33});
  CHECK(t.samples[1].value == Rgb{1.5, 0.25, 3.0});
  CHECK(t.samples[2].phi_i == Approx(1.5 * kPi));
  CHECK(t.samples[2].value[2] == -0.005);
  CHECK(t.missing_count() == 0);
}

TEST_CASE("the hand-written JSON file parses to the values it holds") {
  const BrdfTable t = read_table_file(kData + "tiny.json");
  CHECK(t.metadata.at("material") == "hand-written test");
  CHECK(t.metadata.at("lab_id") == "7");
  REQUIRE(t.size() == 3);
  CHECK(t.samples[0].theta_o == degrees_to_radians(10.0));
  CHECK(t.samples[0].value == Rgb{0.5, 0.6, 0.7});
  CHECK(t.samples[1].missing);
  CHECK(t.samples[2].phi_o == Approx(degrees_to_radians(350.0)));
  CHECK(t.samples[2].value[1] == 2e-4);
}

// ------------------------------------------------------------------------------- rejections

TEST_CASE("the CSV reader rejects each class of bad input with a precise message") {
  const std::string h = "theta_i,phi_i,theta_o,phi_o,r,g,b\n";
  CHECK_THROWS_WITH(read_csv_table("", "a.csv"), Contains("a.csv") && Contains("empty"));
  CHECK_THROWS_WITH(read_csv_table("# only a comment\n", "a.csv"), Contains("empty"));
  CHECK_THROWS_WITH(read_csv_table("theta,phi\n1,2\n", "a.csv"),
                    Contains("line 1") && Contains("expected the header"));
  CHECK_THROWS_WITH(read_csv_table(h, "a.csv"), Contains("no data rows"));
  CHECK_THROWS_WITH(read_csv_table(h + "0,0,0,0,1,2\n", "a.csv"),
                    Contains("line 2") && Contains("expected 7") && Contains("got 6"));
  CHECK_THROWS_WITH(read_csv_table(h + "0,0,0,0,1,2,3\n0,0,abc,0,1,2,3\n", "a.csv"),
                    Contains("line 3") && Contains("theta_o") && Contains("'abc'"));
  CHECK_THROWS_WITH(read_csv_table(h + "0,0,91,0,1,2,3\n", "a.csv"),
                    Contains("theta_o") && Contains("outside [0, 90]"));
  CHECK_THROWS_WITH(read_csv_table(h + "0,400,10,0,1,2,3\n", "a.csv"),
                    Contains("phi_i") && Contains("outside [-360, 360]"));
  CHECK_THROWS_WITH(read_csv_table(h + "nan,0,10,0,1,2,3\n", "a.csv"),
                    Contains("theta_i") && Contains("nan is not allowed"));
  CHECK_THROWS_WITH(read_csv_table(h + "0,0,10,0,1,inf,3\n", "a.csv"),
                    Contains("field g") && Contains("finite"));
  CHECK_THROWS_WITH(read_csv_table(h + "0,0,10,0,1,2,3x\n", "a.csv"), Contains("field b"));
  CHECK_THROWS_WITH(read_csv_table(h + "0,0,10,0,1,,3\n", "a.csv"), Contains("field g"));
  // Truncated mid-row (a cut upload).
  CHECK_THROWS_WITH(read_csv_table(h + "0,0,10,0,1,2,3\n0,0,1", "a.csv"),
                    Contains("line 3") && Contains("expected 7") && Contains("got 3"));
}

TEST_CASE("a gridded CSV cut inside its last number is an error naming the line") {
  // The rule of docs/formats.md: a last row without a line end, on a grid whose nodes after it
  // are all absent, is a cut file. A complete file without the final newline still reads.
  const BrdfTable& table = noisy_utia_table();
  const std::string text = write_csv_table(table);
  REQUIRE(text.back() == '\n');
  require_identical(table, read_csv_table(text.substr(0, text.size() - 1), "whole.csv"));

  // Cut three quarters in, two characters before the end of a row whose last value is a
  // number: that row keeps 7 fields and its last value loses digits ("0.7123" -> "0.71").
  std::size_t end = text.find('\n', 3 * text.size() / 4);
  while (text.compare(end - 3, 3, "nan") == 0) end = text.find('\n', end + 1);
  const std::string cut = text.substr(0, end - 2);
  const std::size_t line = static_cast<std::size_t>(std::count(cut.begin(), cut.end(), '\n')) + 1;
  CHECK_THROWS_WITH(read_csv_table(cut, "cut.csv"),
                    Contains("cut.csv: line " + std::to_string(line) + ":") && Contains("cut") &&
                        Contains("grid nodes after it have no row"));
  // Cut inside an earlier field: too few fields, and the message says the file ends there.
  const std::string early = text.substr(0, text.rfind(',', end) - 3);
  CHECK_THROWS_WITH(read_csv_table(early, "cut.csv"),
                    Contains("expected 7 comma-separated fields") && Contains("looks cut"));
  // Cut right after a line end: every row is whole, which a partial measurement also looks
  // like; it reads, the absent nodes missing.
  const BrdfTable partial = read_csv_table(text.substr(0, end + 1), "partial.csv");
  REQUIRE(partial.grid.has_value());
  CHECK(partial.missing_count() > table.missing_count());
}

TEST_CASE("the JSON reader rejects each class of bad input with a precise message") {
  CHECK_THROWS_WITH(read_json_table("", "b.json"), Contains("b.json") && Contains("empty"));
  CHECK_THROWS_WITH(read_json_table("{\"samples\": [[0,0,0,0,1,2,3]", "b.json"),
                    Contains("byte offset"));
  CHECK_THROWS_WITH(read_json_table("[1,2]", "b.json"), Contains("expected a JSON object"));
  CHECK_THROWS_WITH(read_json_table("{\"sample\": []}", "b.json"),
                    Contains("unknown key \"sample\""));
  CHECK_THROWS_WITH(read_json_table("{\"samples\": []}", "b.json"), Contains("non-empty"));
  CHECK_THROWS_WITH(read_json_table("{\"samples\": [[0,0,0,0,1,2]]}", "b.json"),
                    Contains("samples[0]") && Contains("got 6"));
  CHECK_THROWS_WITH(read_json_table("{\"samples\": [[0,0,0,0,1,2,3],[0,0,0,0,1]]}", "b.json"),
                    Contains("samples[1]") && Contains("expected 7"));
  CHECK_THROWS_WITH(read_json_table("{\"samples\": [[0,0,\"x\",0,1,2,3]]}", "b.json"),
                    Contains("samples[0][2] (theta_o)") && Contains("string"));
  CHECK_THROWS_WITH(read_json_table("{\"samples\": [[0,0,95,0,1,2,3]]}", "b.json"),
                    Contains("samples[0][2]") && Contains("outside [0, 90]"));
  CHECK_THROWS_WITH(read_json_table("{\"samples\": [[null,0,5,0,1,2,3]]}", "b.json"),
                    Contains("samples[0][0]") && Contains("null"));
  CHECK_THROWS_WITH(read_json_table("{\"samples\": [[0,0,5,0,1,\"2\",3]]}", "b.json"),
                    Contains("samples[0][5] (g)"));
  CHECK_THROWS_WITH(
      read_json_table("{\"samples\": [[0,0,5,0,1,2,3]], \"metadata\": {\"a\": [1]}}", "b.json"),
      Contains("metadata[\"a\"]"));
  CHECK_THROWS_WITH(read_json_table("{\"samples\": [5]}", "b.json"), Contains("samples[0]"));
  // A number beyond the double range is nlohmann's out_of_range, not a parse_error.
  CHECK_THROWS_AS(read_json_table("{\"samples\": [[0,0,5,0,1e999,2,3]]}", "b.json"), FormatError);
}

TEST_CASE(
    "the UTIA reader rejects wrong sizes and infinities and keeps negatives and NaN as missing") {
  const std::string good = write_utia_table(noisy_utia_table());
  CHECK_THROWS_WITH(read_utia_table("", "c.bin"), Contains("c.bin") && Contains("got 0"));
  CHECK_THROWS_WITH(read_utia_table(good.substr(0, good.size() - 8), "c.bin"),
                    Contains("exactly 1990656") && Contains("truncated"));
  CHECK_THROWS_WITH(read_utia_table(good + "x", "c.bin"), Contains("got 1990657"));
  const std::size_t offset = 8 * (82944 + 288 * (48 * 1 + 2) + 48 * 3 + 4);
  const std::string with_inf = put_float64(good, offset, INFINITY);
  CHECK_THROWS_WITH(read_utia_table(with_inf, "c.bin"),
                    Contains("byte offset " + std::to_string(offset)) && Contains("channel 1") &&
                        Contains("theta_i 15"));
  const std::string with_nan = put_float64(good, 8 * 5, NAN);
  const std::string with_negative = put_float64(with_nan, 8 * 6, -0.5);
  const BrdfTable t = read_utia_table(with_negative, "c.bin");
  CHECK(t.samples[5].missing);
  CHECK(std::isnan(t.samples[5].value[2]));
  CHECK(t.samples[6].value[0] == -0.5);
  CHECK_THROWS_AS(parse_utia_encoding("gamma"), InvalidArgument);
  CHECK(parse_utia_encoding("UTIA_SCALED") == UtiaEncoding::utia_scaled);
}

TEST_CASE("the ASTM reader rejects each class of bad input with a precise message") {
  const std::string head = "NUM_POINTS 2\nVARS theta_i,phi_i,theta_s,phi_s,R,G,B\n\n";
  const std::string row = "0.1,0.2,0.3,0.4,1,2,3\n";
  CHECK_NOTHROW(read_astm_table(head + row + row, "d.astm"));
  CHECK_THROWS_WITH(read_astm_table("", "d.astm"), Contains("d.astm") && Contains("empty"));
  CHECK_THROWS_WITH(read_astm_table(head + row, "d.astm"),
                    Contains("NUM_POINTS") && Contains("says 2") && Contains("has 1"));
  CHECK_THROWS_WITH(read_astm_table(head + row + row + row, "d.astm"),
                    Contains("line 6") && Contains("more data rows"));
  CHECK_THROWS_WITH(read_astm_table("VARS a,b,c,d,e\n\n" + row, "d.astm"),
                    Contains("missing the NUM_POINTS"));
  CHECK_THROWS_WITH(read_astm_table("NUM_POINTS 1\n\n" + row, "d.astm"),
                    Contains("missing the VARS"));
  CHECK_THROWS_WITH(read_astm_table(head + row + "0.1,7.0,0.3,0.4,1,2,3\n", "d.astm"),
                    Contains("line 5") && Contains("phi_i") && Contains("outside [-2 pi, 2 pi]"));
  CHECK_THROWS_WITH(read_astm_table("NUM_POINTS x\nVARS a,b,c,d,e\n\n" + row, "d.astm"),
                    Contains("line 1") && Contains("positive integer"));
  CHECK_THROWS_WITH(
      read_astm_table("NUM_POINTS 1\nVARS a,b,c,d,e,f,g,h\n\n1,1,1,1,1,1,1,1\n", "d.astm"),
      Contains("4 value columns") && Contains("1 (one channel), 3"));
  // The first data row decides the column count against VARS; later rows against that.
  CHECK_THROWS_WITH(read_astm_table(head + "0.1,0.2,0.3,0.4,1,2\n" + row, "d.astm"),
                    Contains("line 2") && Contains("names 7 columns") && Contains("line 4") &&
                        Contains("has 6 fields"));
  CHECK_THROWS_WITH(read_astm_table(head + row + "0.1,0.2,0.3,0.4,1,2\n", "d.astm"),
                    Contains("line 5") && Contains("expected 7") && Contains("got 6"));
  CHECK_THROWS_WITH(read_astm_table(head + row + "0.1,0.2,x,0.4,1,2,3\n", "d.astm"),
                    Contains("line 5") && Contains("theta_s") && Contains("'x'"));
  CHECK_THROWS_WITH(read_astm_table(head + row + "0.1,0.2,1.6,0.4,1,2,3\n", "d.astm"),
                    Contains("theta_s") && Contains("outside [0, pi/2]"));
  CHECK_THROWS_WITH(read_astm_table(head + row + "0.1,0.2,0.3,0.4,nan,2,3\n", "d.astm"),
                    Contains("field R") && Contains("NaN is not allowed"));
  CHECK_THROWS_WITH(
      read_astm_table("NUM_POINTS 1\nNUM_POINTS 1\nVARS a,b,c,d,e\n\n1,1,1,1,1\n", "d.astm"),
      Contains("appears twice"));
}

// ----------------------------------------------------------------------------------- MERL

namespace {

/// A synthetic MERL file: value = 1500 * (1 + i_theta_h) in every channel (before the channel
/// scale), with cell (0, 0, 0) marked "no data" (negative).
std::string synthetic_merl() {
  std::string bytes(kMerlFileBytes, '\0');
  const std::int32_t dims[3] = {90, 90, 180};
  for (int d = 0; d < 3; ++d) {
    for (int b = 0; b < 4; ++b)
      bytes[static_cast<std::size_t>(4 * d + b)] = static_cast<char>((dims[d] >> (8 * b)) & 0xff);
  }
  // The values only change with i_theta_h (every 16200 cells): write one little-endian block
  // per i_theta_h and copy it.
  for (std::size_t c = 0; c < 3; ++c) {
    for (std::size_t i_theta_h = 0; i_theta_h < 90; ++i_theta_h) {
      const std::size_t start = 12 + (c * 1458000 + i_theta_h * 16200) * 8;
      set_float64(bytes, start, 1500.0 * (1.0 + static_cast<double>(i_theta_h)));
      for (std::size_t k = 1; k < 16200; ++k) std::memcpy(&bytes[start + 8 * k], &bytes[start], 8);
    }
    set_float64(bytes, 12 + c * 1458000 * 8, -1.0);
  }
  return bytes;
}

}  // namespace

TEST_CASE(
    "the MERL reader converts half/difference cells and scales channels and marks negatives "
    "missing") {
  const std::string bytes = synthetic_merl();
  CHECK(detect_table_format(bytes, "x.dat") == TableFormat::merl);
  const BrdfTable t = read_merl_table(bytes, "e.binary");
  CHECK(t.isotropic);
  CHECK_FALSE(t.grid);
  CHECK(t.size() + std::stoul(t.metadata.at("below_horizon_cells")) == 1458000);
  CHECK(t.size() > 700000);
  REQUIRE(t.samples[0].missing);  // cell 0 is above the horizon (theta_h, theta_d tiny)
  std::size_t checked = 0;
  for (std::size_t i = 1; i < t.size(); i += 9973) {
    const BrdfSample& s = t.samples[i];
    REQUIRE_FALSE(s.missing);
    const Vec3 h = half_vector(direction_from_spherical(s.theta_i, s.phi_i),
                               direction_from_spherical(s.theta_o, s.phi_o));
    const double theta_h = spherical_from_direction(h).theta;
    const int i_theta_h = static_cast<int>(std::floor(90.0 * std::sqrt(theta_h / kHalfPi)));
    CHECK(s.value[0] == Approx((1.0 + i_theta_h) * 1500.0 / 1500.0));
    CHECK(s.value[1] == Approx(s.value[0] * 1.15));
    CHECK(s.value[2] == Approx(s.value[0] * 1.66));
    CHECK(s.theta_i <= kHalfPi);
    CHECK(s.theta_o <= kHalfPi);
    ++checked;
  }
  CHECK(checked > 50);
  CHECK_THROWS_WITH(read_merl_table(bytes.substr(0, 1000), "e.binary"),
                    Contains("exactly 34992012") && Contains("got 1000"));
  std::string bad_header = bytes;
  bad_header[8] = 90;
  CHECK_THROWS_WITH(read_merl_table(bad_header, "e.binary"),
                    Contains("90 90 90") && Contains("expected 90 90 180"));
  CHECK_THROWS_WITH(read_merl_table("abc", "e.binary"), Contains("12-byte header"));
  CHECK_THROWS_WITH(read_merl_table("", "e.binary"),
                    Contains("e.binary") && Contains("got only 0"));
  CHECK_THROWS_WITH(read_merl_table(put_float64(bytes, 12 + 8 * 77, NAN), "e.binary"),
                    Contains("byte offset " + std::to_string(12 + 8 * 77)) && Contains("NaN"));
}

TEST_CASE("half/difference conversion puts the half vector at theta_h and phi_h") {
  Vec3 k1, k2;
  directions_from_half_difference(0.4, 1.1, 0.3, 2.0, k1, k2);
  const Spherical h = spherical_from_direction(half_vector(k1, k2));
  CHECK(h.theta == Approx(0.4));
  CHECK(h.phi == Approx(1.1));
  CHECK(std::acos(k1.dot(half_vector(k1, k2))) == Approx(0.3));
}

// ------------------------------------------------------------------------------- detection

TEST_CASE("formats are detected by content and size before the extension") {
  const BrdfTable& utia = noisy_utia_table();
  CHECK(detect_table_format(write_utia_table(utia), "a.csv") == TableFormat::utia);
  CHECK(detect_table_format(write_json_table(utia), "a.bin") == TableFormat::json);
  CHECK(detect_table_format("  \n{\"samples\": []}", "noext") == TableFormat::json);
  CHECK(detect_table_format(read_file_bytes(kData + "tiny.astm"), "a.csv") == TableFormat::astm);
  CHECK(detect_table_format(read_file_bytes(kData + "tiny.csv"), "a.json") == TableFormat::csv);
  CHECK(detect_table_format("garbage", "a.csv") == TableFormat::csv);  // extension fallback
  // A UTF-8 byte-order mark (spreadsheet exports) is skipped by detection and the readers.
  const std::string bom = "\xEF\xBB\xBF";
  CHECK(detect_table_format(bom + read_file_bytes(kData + "tiny.csv"), "x") == TableFormat::csv);
  CHECK(read_table(bom + read_file_bytes(kData + "tiny.csv"), "x").size() == 4);
  CHECK(read_table(bom + read_file_bytes(kData + "tiny.astm"), "x").size() == 3);
  CHECK(read_table(bom + read_file_bytes(kData + "tiny.json"), "x").size() == 3);
  // A text table that happens to have the UTIA size is still text.
  std::string padded = read_file_bytes(kData + "tiny.csv");
  padded.resize(kUtiaFileBytes, '\n');
  CHECK(detect_table_format(padded, "x") == TableFormat::csv);
  // The core's text names no CLI flag (the service answers with it too).
  CHECK_THROWS_WITH(detect_table_format("garbage", "upload"),
                    Contains("upload") && Contains("name the format") && !Contains("--format"));
  CHECK_THROWS_WITH(detect_table_format("", "upload"), Contains("empty"));
  // Forced format overrides detection (and then fails on content that does not fit).
  ReadOptions as_csv;
  as_csv.format = TableFormat::csv;
  CHECK_THROWS_AS(read_table(read_file_bytes(kData + "tiny.json"), "x", as_csv), FormatError);
  CHECK(parse_table_format("BIN") == TableFormat::utia);
  CHECK_THROWS_WITH(parse_table_format("xml"), Contains("csv, json, utia, merl, astm"));
  CHECK(format_from_extension("dir.v1/file") == std::nullopt);
  CHECK(format_from_extension("x/a.BINARY") == TableFormat::merl);
}

TEST_CASE("grid detection refuses sparse or duplicated samples") {
  std::vector<BrdfSample> samples(3);
  samples[1].theta_i = 0.1;
  samples[2].theta_o = 0.2;  // 3 samples on 2x1x2x1 = 4 nodes: a grid
  CHECK(find_regular_grid(samples));
  samples[2].phi_o = 0.3;  // now 2x1x2x2 = 8 nodes for 3 samples: too sparse
  CHECK_FALSE(find_regular_grid(samples));
  std::vector<BrdfSample> duplicated(2);
  CHECK_FALSE(find_regular_grid(duplicated));
}
