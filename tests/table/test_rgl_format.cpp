// The RGL .bsdf reader (core/formats/tensor_file.h, rgl_warp.h, rgl_format.h): the tiny file
// of tests/data/table (the database's layout, values checkable by hand), the warp against an
// independent integration, detection, and one rejection per class of bad input.
#include <catch2/catch.hpp>

#include <cmath>
#include <cstring>
#include <fstream>
#include <sstream>

#include "formats/read_any_table.h"
#include "formats/rgl_format.h"
#include "formats/rgl_warp.h"
#include "formats/table_format.h"
#include "formats/tensor_file.h"
#include "math/errors.h"
#include "table/rgl_test_file.h"

using namespace brdfmap;
using brdfmap::test::RglTestFile;
using Catch::Matchers::Contains;

namespace {

const std::string kTiny = BRDFMAP_TEST_DATA_DIR "/table/tiny_rgl.bsdf";

std::string file_bytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

}  // namespace

TEST_CASE("the tiny RGL file reads as its hand-computed samples", "[table][rgl]") {
  const std::string bytes = file_bytes(kTiny);
  REQUIRE(detect_table_format(bytes, "tiny") == TableFormat::rgl);
  const BrdfTable table = read_any_table(bytes, kTiny);
  CHECK(table.isotropic);
  CHECK(table.metadata.at("description") == "tiny test");
  CHECK(table.metadata.at("padded_theta_i_slices") == "1");
  // Constant vndf: node (ix, iy) stands for u_m = (ix / 2, iy / 2); with ndf = sigma = 1 the
  // value is rgb / (4 cos theta_o), rgb = (c + 1) + 0.1 ix + 0.01 iy + slice. The reader
  // emits the nodes slice by slice, iy outer, ix inner, leaving out those below the horizon.
  std::size_t next = 0;
  const double theta_nodes[3] = {0.0, 0.5, kHalfPi};
  for (int slice = 0; slice < 3; ++slice) {
    const Vec3 k_i = direction_from_spherical(theta_nodes[slice], 0.0);
    for (int iy = 0; iy < 3; ++iy) {
      for (int ix = 0; ix < 3; ++ix) {
        const Vec3 m = direction_from_spherical((ix / 2.0) * (ix / 2.0) * kHalfPi, (iy - 1.0) * kPi);
        const Vec3 k_o = m * (2.0 * k_i.dot(m)) - k_i;
        if (k_o.z <= 1e-6) continue;
        REQUIRE(next < table.samples.size());
        const BrdfSample& s = table.samples[next++];
        CHECK(s.theta_i == Approx(theta_nodes[slice]).margin(1e-6));
        CHECK(s.theta_o == Approx(std::acos(k_o.z)).margin(1e-6));
        // The 90 deg slice is padding (a copy of 0.5 rad): missing.
        CHECK(s.missing == (slice == 2));
        if (s.missing) continue;
        for (int c = 0; c < 3; ++c) {
          const double rgb = (c + 1) + 0.1 * ix + 0.01 * iy + slice;
          CHECK(s.value[c] == Approx(rgb / (4.0 * k_o.z)).epsilon(1e-5));
        }
      }
    }
  }
  CHECK(next == table.samples.size());
  CHECK(table.observed_count() == 12);
}

TEST_CASE("the RGL warp's inverse is the integral of its bilinear density", "[table][rgl]") {
  // A 4 x 3 density, one parameter with two nodes.
  const std::vector<double> slice0{1, 2, 3, 4, 2, 2, 1, 1, 0.5, 3, 2, 1};
  const std::vector<double> slice1{4, 1, 1, 1, 1, 2, 3, 4, 2, 2, 2, 2};
  std::vector<double> values(slice0);
  values.insert(values.end(), slice1.begin(), slice1.end());
  const ParametricWarp2D warp(values, 4, 3, {{0.0, 1.0}}, true, true);
  // The independent computation: the bilinear density of the parameter-weighted mix,
  // integrated numerically (midpoint rule) as marginal in y, then conditional in x.
  const double t = 0.3;
  const auto density = [&](double x, double y) {
    const auto at = [&](const std::vector<double>& g) {
      const double gx = x * 3.0, gy = y * 2.0;
      const int cx = std::min(2, static_cast<int>(gx)), cy = std::min(1, static_cast<int>(gy));
      const double fx = gx - cx, fy = gy - cy;
      const auto v = [&](int i, int j) { return g[j * 4 + i]; };
      return (1 - fy) * ((1 - fx) * v(cx, cy) + fx * v(cx + 1, cy)) +
             fy * ((1 - fx) * v(cx, cy + 1) + fx * v(cx + 1, cy + 1));
    };
    // Each slice is normalised before mixing, as the loaders do.
    const auto total = [&](const std::vector<double>& g) {
      double s = 0.0;
      for (int j = 0; j < 2; ++j)
        for (int i = 0; i < 3; ++i)
          s += (g[j * 4 + i] + g[j * 4 + i + 1] + g[(j + 1) * 4 + i] + g[(j + 1) * 4 + i + 1]) / 4.0 / 6.0;
      return s;
    };
    return (1 - t) * at(slice0) / total(slice0) + t * at(slice1) / total(slice1);
  };
  const UnitPoint p{0.62, 0.37};
  const int n = 2000;
  double below_y = 0.0, row_below_x = 0.0, row_total = 0.0;
  for (int j = 0; j < n; ++j) {
    const double y = (j + 0.5) / n;
    double row = 0.0;
    for (int i = 0; i < n; ++i) row += density((i + 0.5) / n, y) / n;
    if (y < p[1]) below_y += row / n;
  }
  for (int i = 0; i < n; ++i) {
    const double x = (i + 0.5) / n;
    row_total += density(x, p[1]) / n;
    if (x < p[0]) row_below_x += density(x, p[1]) / n;
  }
  const auto [u, pdf] = warp.invert(p, {t});
  CHECK(u[1] == Approx(below_y).margin(2e-3));
  CHECK(u[0] == Approx(row_below_x / row_total).margin(2e-3));
  CHECK(pdf == Approx(density(p[0], p[1])).epsilon(1e-9));
  // sample is invert's inverse.
  const auto [back, back_pdf] = warp.sample(u, {t});
  CHECK(back[0] == Approx(p[0]).margin(1e-9));
  CHECK(back[1] == Approx(p[1]).margin(1e-9));
  CHECK(back_pdf == Approx(pdf).epsilon(1e-9));
}

TEST_CASE("an RGL material evaluates its own nodes", "[table][rgl]") {
  const std::string bytes = file_bytes(kTiny);
  const RglMaterial material = parse_rgl_material(bytes, kTiny);
  for (const BrdfSample& s : read_rgl_table(bytes, kTiny).samples) {
    // At the pole (theta_m = 0) the nodes of every azimuth are one direction.
    if (s.missing || std::abs(s.theta_o - s.theta_i) < 1e-6) continue;
    const Rgb value = material.evaluate(direction_from_spherical(s.theta_i, s.phi_i),
                                        direction_from_spherical(s.theta_o, s.phi_o));
    for (int c = 0; c < 3; ++c) CHECK(value[c] == Approx(s.value[c]).epsilon(1e-6));
  }
  // Below either horizon there is no reflection.
  const Rgb below = material.evaluate({0.0, 0.0, 1.0}, {1.0, 0.0, -0.1});
  CHECK(below == Rgb{0.0, 0.0, 0.0});
}

TEST_CASE("a spectral RGL file reads as linear sRGB of its spectra", "[table][rgl]") {
  RglTestFile rgb;
  RglTestFile spectral;
  spectral.fields.erase(spectral.fields.begin() + 7);  // rgb
  spectral.fields.push_back({"wavelengths", TensorType::float32, {4},
                             float32_bytes({400.0f, 500.0f, 600.0f, 700.0f})});
  // A flat spectrum (0.5 at every band) is grey 0.5; the rgb file holds 0.5 in each channel.
  spectral.fields.push_back({"spectra", TensorType::float32, {1, 2, 4, 4, 4},
                             float32_bytes(std::vector<float>(128, 0.5f))});
  const BrdfTable from_rgb = read_rgl_table(rgb.bytes(), "rgb.bsdf");
  const BrdfTable from_spectra = read_rgl_table(spectral.bytes(), "spectral.bsdf");
  REQUIRE(from_rgb.samples.size() == from_spectra.samples.size());
  for (std::size_t i = 0; i < from_rgb.samples.size(); ++i) {
    // (The second slice repeats the first: padding, missing in both.)
    REQUIRE(from_spectra.samples[i].missing == from_rgb.samples[i].missing);
    if (from_rgb.samples[i].missing) continue;
    for (int c = 0; c < 3; ++c) {
      CHECK(from_spectra.samples[i].value[c] ==
            Approx(from_rgb.samples[i].value[c]).epsilon(1e-6));
    }
  }
  // Bands outside 360-830 nm are left out; none inside is an error.
  spectral["wavelengths"].bytes = float32_bytes({900.0f, 950.0f, 1000.0f, 1050.0f});
  CHECK_THROWS_WITH(read_rgl_table(spectral.bytes(), "ir.bsdf"), Contains("360-830 nm"));
}

TEST_CASE("RGL files with bad fields are refused naming the field", "[table][rgl]") {
  CHECK_NOTHROW(read_rgl_table(RglTestFile().bytes(), "ok.bsdf"));
  SECTION("magic") {
    std::string bytes = RglTestFile().bytes();
    bytes[0] = 'T';
    CHECK_THROWS_WITH(parse_tensor_file(bytes, "x.bsdf"), Contains("tensor_file"));
  }
  SECTION("version") {
    std::string bytes = RglTestFile().bytes();
    bytes[12] = 2;
    CHECK_THROWS_WITH(read_rgl_table(bytes, "x.bsdf"), Contains("version 2.0"));
  }
  SECTION("truncated header") {
    const std::string bytes = RglTestFile().bytes().substr(0, 40);
    CHECK_THROWS_AS(read_rgl_table(bytes, "x.bsdf"), FormatError);
  }
  SECTION("data past the end") {
    const std::string bytes = RglTestFile().bytes();
    CHECK_THROWS_WITH(read_rgl_table(bytes.substr(0, bytes.size() - 4), "x.bsdf"),
                      Contains("past the end"));
  }
  SECTION("missing field") {
    RglTestFile parts;
    parts.fields.erase(parts.fields.begin() + 4);  // ndf
    CHECK_THROWS_WITH(read_rgl_table(parts.bytes(), "x.bsdf"), Contains("'ndf' is missing"));
  }
  SECTION("wrong type") {
    RglTestFile parts;
    parts["jacobian"].type = TensorType::int8;
    CHECK_THROWS_WITH(read_rgl_table(parts.bytes(), "x.bsdf"), Contains("'jacobian' must be uint8"));
  }
  SECTION("wrong shape") {
    RglTestFile parts;
    parts["vndf"].shape = {1, 1, 6, 3};
    CHECK_THROWS_WITH(read_rgl_table(parts.bytes(), "x.bsdf"), Contains("'vndf' must have shape"));
  }
  SECTION("a value grid that is not square") {
    // Mitsuba 3's and pbrt-v4's loaders refuse it.
    RglTestFile parts;
    parts["luminance"].shape = {1, 2, 2, 8};
    parts["rgb"].shape = {1, 2, 3, 2, 8};
    CHECK_THROWS_WITH(read_rgl_table(parts.bytes(), "x.bsdf"), Contains("a square grid"));
  }
  SECTION("non-finite value") {
    RglTestFile parts;
    parts["rgb"].bytes = float32_bytes(std::vector<float>(96, std::nanf("")));
    CHECK_THROWS_WITH(read_rgl_table(parts.bytes(), "x.bsdf"), Contains("'rgb' element 0"));
  }
  SECTION("negative density") {
    RglTestFile parts;
    parts["ndf"].bytes = float32_bytes({1, 1, -1, 1, 1, 1});
    CHECK_THROWS_WITH(read_rgl_table(parts.bytes(), "x.bsdf"), Contains("'ndf' element 2"));
  }
  SECTION("theta_i not increasing") {
    RglTestFile parts;
    parts["theta_i"].bytes = float32_bytes({0.5f, 0.5f});
    CHECK_THROWS_WITH(read_rgl_table(parts.bytes(), "x.bsdf"), Contains("strictly increasing"));
  }
  SECTION("unknown element type") {
    std::string bytes = RglTestFile().bytes();
    // The first field entry: name length (2) + "description" (11) + rank (2), then the type.
    bytes[18 + 2 + 11 + 2] = 12;
    CHECK_THROWS_WITH(read_rgl_table(bytes, "x.bsdf"), Contains("element type 12"));
  }
}
