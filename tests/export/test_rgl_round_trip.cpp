// The RGL .bsdf export (core/export/rgl_writer.h) read back by the decoder that follows
// Mitsuba 3's and pbrt-v4's loaders (core/formats/rgl_format.h): the file reproduces the fit
// over the whole hemisphere, and its nodes exactly.
#include <algorithm>
#include <catch2/catch.hpp>
#include <cmath>
#include <random>

#include "export/fit_export.h"
#include "export/rgl_round_trip.h"
#include "export/rgl_writer.h"
#include "export_test_support.h"
#include "formats/rgl_format.h"
#include "formats/tensor_file.h"
#include "model/fitted_brdf.h"

using namespace brdfmap;

namespace {

RglMaterial written(const FittedBrdf& brdf, bool isotropic, const RglWriteOptions& options) {
  return parse_rgl_material(rgl_bytes(brdf, isotropic, "test fit", options), "<written>");
}

/// With the options the exports use (rgl_default_options).
RglMaterial written(const FittedBrdf& brdf, bool isotropic) {
  return written(brdf, isotropic, rgl_default_options(isotropic));
}

}  // namespace

// The bounds are the writer's measured accuracy (rgl_writer.h) with a small margin: a change
// that makes the file interpolate worse fails here.
TEST_CASE("an isotropic fit written as RGL matches it as the loaders interpolate",
          "[export][rgl]") {
  struct Case {
    double alpha, hemisphere, within_80;
  };
  // Measured: hemisphere 0.0074, 0.0063, 0.0062, 0.0070; within 80 deg 0.0051, 0.0033,
  // 0.0033, 0.0028. Before the rows of the value grid followed the horizon's swing and the
  // warp's lobe was widened (rgl_writer.cpp) the narrowest lobe gave 0.0242 (0.0145), above
  // the 0.02 the export promises.
  const Case c = GENERATE(Case{0.012, 0.0085, 0.0060}, Case{0.05, 0.0072, 0.0038},
                          Case{0.15, 0.0071, 0.0038}, Case{0.4, 0.0080, 0.0032});
  const FittedBrdf brdf(test::model_with(test::elliptical_lobe(c.alpha, c.alpha, 0.0),
                                         {0.3, 0.2, 0.1}, {0.04, 0.04, 0.04}));
  const RglMaterial file = written(brdf, true);
  CHECK(file.isotropic);
  CHECK(file.jacobian);
  CHECK(file.description == "test fit");
  const RglRoundTrip error = rgl_round_trip(file, brdf, 20000);
  INFO("alpha " << c.alpha << ": log RMS " << error.hemisphere << ", within 80 deg "
                << error.within);
  CHECK(error.hemisphere < c.hemisphere);
  CHECK(error.within < c.within_80);
  // The export's promise (docs/exports.md): at most 2 % log RMS over the hemisphere.
  CHECK(error.hemisphere <= 0.02);
}

TEST_CASE("an anisotropic fit written as RGL matches it as the loaders interpolate",
          "[export][rgl]") {
  struct Case {
    const char* name;
    DensityParameters lobe;
    double hemisphere, within_80;
  };
  // Measured 0.0128 (within 80 deg 0.0079), 0.0137 (0.0095) and 0.0189 (0.0155); worst of six
  // seeds 0.0130, 0.0146 and 0.0194. With point values at the nodes instead of the
  // least-squares fit (rgl_writer.cpp, fit_values) 0.0145 (0.0092), 0.0151 (0.0115) and 0.0223,
  // the narrow lobe's worst seed 0.0241, above the export's 0.02. Before the incidence nodes
  // moved towards grazing and the horizon ramp was raised 0.0153 (0.0090) and 0.0174 (0.0119);
  // with a round warp lobe (w 0.5) and 16 x 61 slices of 64 x 64 0.0183 (0.0104) and 0.040
  // (0.0245). Before that, with 25 phi_i slices, the first was 0.045.
  const Case c = GENERATE(
      Case{"elliptical 0.2 x 0.067", test::elliptical_lobe(0.2, 0.2 / 3.0, 0.4), 0.0140, 0.0088},
      Case{"GGX profile 0.35 x 0.05", test::ggx_profile_lobe(0.35, 0.05, 0.0), 0.0150, 0.0105},
      Case{"narrow 0.3 x 0.02", test::elliptical_lobe(0.3, 0.02, 0.0), 0.0200, 0.0170});
  const FittedBrdf brdf(test::model_with(c.lobe, {0.3, 0.2, 0.1}, {0.04, 0.04, 0.04}));
  // The export's own file (rgl_default_options: 20 theta_i x 61 phi_i slices of 56 x 56, 81 MB).
  const RglMaterial file = written(brdf, false);
  CHECK_FALSE(file.isotropic);
  CHECK(file.reduction == 1);
  CHECK(file.theta_i.size() == 20);
  CHECK(file.phi_i.size() == 61);
  // The incidence nodes lie closer together towards grazing incidence, where a row's horizon
  // moves fastest (theta_k = 89 deg sin(90 deg (k / 19)^0.8)).
  CHECK(file.theta_i.back() == Approx(degrees_to_radians(89.0)).epsilon(1e-6));
  CHECK(file.theta_i[1] == Approx(degrees_to_radians(89.0) *
                                  std::sin(kHalfPi * std::pow(1.0 / 19.0, 0.8))).epsilon(1e-6));
  CHECK(file.theta_i[19] - file.theta_i[18] < file.theta_i[1] - file.theta_i[0]);
  const RglRoundTrip error = rgl_round_trip(file, brdf, 20000);
  INFO(c.name << ": log RMS " << error.hemisphere << ", within 80 deg " << error.within);
  CHECK(error.hemisphere < c.hemisphere);
  CHECK(error.within < c.within_80);
  CHECK(error.hemisphere <= 0.02);
  // A few grazing pairs weigh heavily in one seed's figure: the promise holds on each of the
  // six seeds bench_export reports.
  for (const unsigned seed : {11u, 13u, 17u, 19u, 23u}) {
    const RglRoundTrip other = rgl_round_trip(file, brdf, 20000, 80.0, seed);
    INFO("seed " << seed << ": log RMS " << other.hemisphere);
    CHECK(other.hemisphere <= 0.02);
  }
}

TEST_CASE("least-squares node values interpolate a slice better than point values",
          "[export][rgl]") {
  // Within a slice (k_i on a theta_i and phi_i node, so that only the value grid's bilinear
  // interpolation is between the file and the fit) the fitted nodes (RglWriteOptions::
  // least_squares_values) match the fit more closely than its values at the nodes, for
  // pairs away from the horizon (k_o within 80 deg). Measured on this file (the export's
  // options but 13 phi_i slices instead of 61): log RMS 0.0104 against 0.0125.
  const FittedBrdf brdf(
      test::model_with(test::elliptical_lobe(0.3, 0.02, 0.0), {0.3, 0.2, 0.1}, {0.04, 0.04, 0.04}));
  RglWriteOptions options = rgl_default_options(false);
  options.phi_i_nodes = 13;
  REQUIRE(options.least_squares_values);
  const RglMaterial fitted = written(brdf, false, options);
  options.least_squares_values = false;
  const RglMaterial point = written(brdf, false, options);
  // The fit can ring below zero next to a narrow lobe; the writer clamps it (a renderer
  // would otherwise evaluate a negative BRDF there).
  CHECK(*std::min_element(fitted.stored_values.begin(), fitted.stored_values.end()) >= 0.0);
  std::mt19937 rng(5);
  std::uniform_int_distribution<std::size_t> theta_node(0, options.theta_i_nodes - 1);
  std::uniform_int_distribution<std::size_t> phi_node(0, options.phi_i_nodes - 1);
  double sum_fitted = 0.0, sum_point = 0.0;
  int count = 0;
  while (count < 20000) {
    const Vec3 k_i =
        direction_from_spherical(fitted.theta_i[theta_node(rng)], fitted.phi_i[phi_node(rng)]);
    const Vec3 k_o = uniform_hemisphere_direction(rng);
    if (k_o.z < std::cos(degrees_to_radians(80.0))) continue;
    const Rgb expected = *brdf.evaluate(k_i, k_o);
    const Rgb a = fitted.evaluate(k_i, k_o), b = point.evaluate(k_i, k_o);
    for (int ch = 0; ch < 3; ++ch) {
      const double la = std::log((std::max(0.0, a[ch]) + 1e-3) / (expected[ch] + 1e-3));
      const double lb = std::log((std::max(0.0, b[ch]) + 1e-3) / (expected[ch] + 1e-3));
      sum_fitted += la * la;
      sum_point += lb * lb;
    }
    ++count;
  }
  const double fitted_rms = std::sqrt(sum_fitted / (3.0 * count));
  const double point_rms = std::sqrt(sum_point / (3.0 * count));
  INFO("log RMS within the slices: fitted " << fitted_rms << ", point values " << point_rms);
  CHECK(fitted_rms < 0.9 * point_rms);
}

TEST_CASE("an anisotropic RGL file's warp lobe follows the fit's lobe", "[export][rgl]") {
  // The ndf field of an anisotropic file is an elliptical lobe estimated from the BRDF: at a
  // half-vector elevation beyond the lobe's narrow width its azimuth of largest density is
  // the lobe's long axis, as the BRDF's own largest value at normal incidence says; with a
  // round warp lobe (the writer before) every azimuth had the same density.
  const double phi0 = GENERATE(0.0, 0.5, 1.2);
  const FittedBrdf brdf(test::model_with(test::elliptical_lobe(0.3, 0.06, phi0), {0.1, 0.1, 0.1},
                                         {0.04, 0.04, 0.04}));
  // The ndf field does not depend on the slices: a small file.
  RglWriteOptions options;
  options.theta_i_nodes = 4;
  options.phi_i_nodes = 5;
  options.grid_nodes = 16;
  const RglMaterial file = written(brdf, false, options);
  const double theta_m = degrees_to_radians(8.0);
  const Vec3 normal{0.0, 0.0, 1.0};
  double best_file = -1.0, best_brdf = -1.0, phi_file = 0.0, phi_brdf = 0.0;
  double lowest_file = 1e300;
  for (int k = 0; k < 360; ++k) {
    const double phi = kPi * k / 360.0;  // a lobe is symmetric under phi -> phi + pi
    const double d = file.ndf.eval({rgl_u_from_theta(theta_m), rgl_u_from_phi(phi)}, {});
    const Vec3 m = direction_from_spherical(theta_m, phi);
    const double f = (*brdf.evaluate(normal, m * (2.0 * m.z) - normal))[0];
    if (d > best_file) best_file = d, phi_file = phi;
    if (f > best_brdf) best_brdf = f, phi_brdf = phi;
    lowest_file = std::min(lowest_file, d);
  }
  INFO("phi0 " << phi0 << ": file's long axis " << phi_file << ", the BRDF's " << phi_brdf
                << "; density along / across it " << best_file / lowest_file);
  const double apart = std::abs(std::remainder(phi_file - phi_brdf, kPi));
  CHECK(apart < degrees_to_radians(3.0));
  // Elongated (measured 3.3, 2.9, 2.9; the warp is widened and holds a broad share).
  CHECK(best_file > 2.5 * lowest_file);
}

TEST_CASE("the nodes of a written RGL file read back as the fit's values", "[export][rgl]") {
  const FittedBrdf brdf(test::model_with(test::elliptical_lobe(0.2, 0.2, 0.0),
                                         {0.25, 0.25, 0.25}, {0.04, 0.04, 0.04}));
  const std::string bytes = rgl_bytes(brdf, true, "nodes");
  const BrdfTable table = read_rgl_table(bytes, "<written>");
  REQUIRE(table.samples.size() > 10000);
  double worst = 0.0;
  for (const BrdfSample& s : table.samples) {
    // Why the limit: near the horizon the value is divided by a small cos theta_o, which
    // magnifies float32 rounding.
    if (s.missing || s.theta_o > degrees_to_radians(85.0)) continue;
    const Rgb expected = *brdf.evaluate(direction_from_spherical(s.theta_i, s.phi_i),
                                        direction_from_spherical(s.theta_o, s.phi_o));
    for (int c = 0; c < 3; ++c) {
      worst = std::max(worst, std::abs(s.value[c] - expected[c]) / (expected[c] + 1e-3));
    }
  }
  // float32 storage and the float32 warp fields bound the agreement.
  CHECK(worst < 1e-3);
}

TEST_CASE("a written RGL file has the fields and shapes the renderers check", "[export][rgl]") {
  const FittedBrdf brdf(test::model_with(test::elliptical_lobe(0.2, 0.2, 0.0),
                                         {0.25, 0.25, 0.25}, {0.04, 0.04, 0.04}));
  RglWriteOptions options;
  options.theta_i_nodes = 6;
  options.grid_nodes = 8;
  options.warp_nodes = 16;
  options.warp_azimuths = 4;
  const std::string bytes = rgl_bytes(brdf, true, "shapes", options);
  const TensorFields fields = parse_tensor_file(bytes, "<written>");
  const auto shape = [&](const char* name) { return fields.at(name).shape; };
  using Shape = std::vector<std::uint64_t>;
  CHECK(shape("theta_i") == Shape{6});
  CHECK(shape("phi_i") == Shape{1});
  CHECK(shape("ndf") == Shape{2, 16});
  CHECK(shape("sigma") == Shape{2, 16});
  CHECK(shape("vndf") == Shape{1, 6, 4, 16});
  // Both loaders refuse a value grid that is not square (luminance [.., n, n], rgb or
  // spectra [.., n, n]), and one whose luminance and values differ in size.
  CHECK(shape("luminance") == Shape{1, 6, 8, 8});
  CHECK(shape("rgb") == Shape{1, 6, 3, 8, 8});
  CHECK(shape("jacobian") == Shape{1});
  CHECK(fields.at("jacobian").type == TensorType::uint8);
  CHECK(fields.at("description").type == TensorType::uint8);
  for (const char* name : {"theta_i", "phi_i", "ndf", "sigma", "vndf", "luminance", "rgb"}) {
    CHECK(fields.at(name).type == TensorType::float32);
  }
  // Field data is 8-byte aligned, as Mitsuba's tensor_io writes it.
  for (const auto& [name, field] : fields) {
    CHECK((field.data.data() - bytes.data()) % 8 == 0);
  }
}

TEST_CASE("a spectral RGL file has pbrt-v4's fields and reads back as the RGB one", "[export][rgl]") {
  const FittedBrdf brdf(test::model_with(test::elliptical_lobe(0.15, 0.15, 0.0),
                                         {0.5, 0.2, 0.05}, {0.04, 0.04, 0.04}));
  RglWriteOptions options = rgl_default_options(true);
  options.spectral = true;
  const std::string bytes = rgl_bytes(brdf, true, "spectral", options);
  const TensorFields fields = parse_tensor_file(bytes, "<written>");
  // pbrt-v4's MeasuredBxDFData needs wavelengths [n] and spectra [phi, theta, n, y, x].
  REQUIRE(fields.count("wavelengths"));
  REQUIRE(fields.count("spectra"));
  CHECK_FALSE(fields.count("rgb"));
  CHECK(fields.at("wavelengths").type == TensorType::float32);
  CHECK(fields.at("wavelengths").shape == std::vector<std::uint64_t>{21});
  CHECK(fields.at("spectra").shape.size() == 5);
  CHECK(fields.at("spectra").shape[2] == 21);
  CHECK(fields.at("wavelengths").value(0) == 380.0);
  CHECK(fields.at("wavelengths").value(20) == 780.0);
  // The reader reduces the spectra to linear sRGB: the RGB file's values come back.
  const RglMaterial spectral = parse_rgl_material(bytes, "<spectral>");
  const RglMaterial rgb = written(brdf, true);
  std::mt19937 rng(3);
  for (int i = 0; i < 2000; ++i) {
    const Vec3 k_i = uniform_hemisphere_direction(rng), k_o = uniform_hemisphere_direction(rng);
    const Rgb a = spectral.evaluate(k_i, k_o), b = rgb.evaluate(k_i, k_o);
    for (int c = 0; c < 3; ++c) CHECK(a[c] == Approx(b[c]).epsilon(1e-4).margin(1e-6));
  }
  CHECK(parse_export_target("rgl-spectral") == ExportTarget::rgl_spectral);
}

TEST_CASE("a written RGL file samples k_o in proportion to f_r cos theta_o", "[export][rgl]") {
  // The loaders sample s from the luminance field, then u_m = vndf(s); the density of k_o is
  // luminance(s) vndf(u_m) / (2 pi^2 u_m sin theta_m 4 (k_i . m)). The writer chooses the
  // luminance so that this is the file's own f_r cos theta_o over its integral: the ratio of
  // the two is then one constant per incidence, up to interpolating a product (measured spread
  // 1.5 %, 6.2 % and 8.4 % at theta_i 0, 56 and 84 deg; 0.4 %, 3.5 % and 7.8 % with the warp
  // as narrow as the lobe, 19 % at 84 deg with it twice as wide; without the factor k_i . m
  // it would be some 30 %).
  const FittedBrdf brdf(test::model_with(test::elliptical_lobe(0.15, 0.15, 0.0),
                                         {0.3, 0.2, 0.1}, {0.04, 0.04, 0.04}));
  const RglMaterial file = written(brdf, true);
  for (const std::size_t t : {std::size_t{0}, std::size_t{10}, std::size_t{18}}) {
    const double theta_in = file.theta_i[t];
    const Vec3 k_i = direction_from_spherical(theta_in, 0.0);
    const std::vector<double> incidence{0.0, theta_in};
    double lowest = 1e300, highest = 0.0;
    for (int a = 1; a <= 40; ++a) {
      for (int b = 0; b < 36; ++b) {
        const Vec3 k_o = direction_from_spherical(degrees_to_radians(2.0 * a), kTwoPi * b / 36.0);
        const Vec3 m = (k_i + k_o).normalized();
        const double theta_m = std::acos(m.z);
        UnitPoint u_m{rgl_u_from_theta(theta_m), rgl_u_from_phi(std::atan2(m.y, m.x))};
        u_m[1] -= std::floor(u_m[1]);
        const auto [s, vndf_density] = file.vndf.invert(u_m, incidence);
        const double luminance_density = file.luminance.invert(s, incidence).second;
        const double pdf = luminance_density * vndf_density /
                           (2.0 * kPi * kPi * u_m[0] * std::sin(theta_m) * 4.0 * k_i.dot(m));
        const Rgb f = file.evaluate(k_i, k_o);
        const double target = (f[0] + f[1] + f[2]) / 3.0 * k_o.z;
        lowest = std::min(lowest, pdf / target);
        highest = std::max(highest, pdf / target);
      }
    }
    INFO("theta_i " << theta_in << ": pdf / (f_r cos theta_o) from " << lowest << " to " << highest);
    CHECK(highest < 1.1 * lowest);
  }
}
