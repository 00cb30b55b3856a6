// TableInterpolator: exactness on multilinear data, the no-data rule, edge clamping, wrap.
#include <catch2/catch.hpp>
#include <cmath>
#include <limits>
#include <string>

#include "math/errors.h"
#include "synth/analytic_brdfs.h"
#include "synth/sample_table.h"
#include "table/table_grid.h"
#include "table/table_interpolator.h"

using namespace brdfmap;

namespace {

/// Multilinear in the four grid coordinates (a product of affine factors), per channel.
Rgb multilinear(double theta_i, double phi_i, double theta_o, double phi_o) {
  const double base =
      (1.0 + 2.0 * theta_i) * (0.5 + phi_i) * (3.0 - theta_o) * (1.0 + 0.25 * phi_o);
  return {base, 2.0 * base + theta_i, base - 0.5 * phi_o};
}

/// A table on a non-uniform theta grid (to exercise the binary-search path) and a uniform phi
/// grid, filled with the multilinear function.
BrdfTable multilinear_table(bool uniform_theta) {
  RegularGrid grid;
  grid.theta_i = uniform_theta ? std::vector<double>{0.0, 0.25, 0.5, 0.75, 1.0}
                               : std::vector<double>{0.0, 0.2, 0.5, 0.9, 1.3};
  grid.theta_o = {0.0, 0.3, 0.7, 1.2};
  for (int i = 0; i < 12; ++i) grid.phi_i.push_back(i * kTwoPi / 12.0);
  for (int i = 0; i < 8; ++i) grid.phi_o.push_back(i * kTwoPi / 8.0);
  BrdfTable table;
  table.samples = regular_grid_samples(grid);
  for (BrdfSample& s : table.samples) s.value = multilinear(s.theta_i, s.phi_i, s.theta_o, s.phi_o);
  table.grid = grid;
  return table;
}

}  // namespace

TEST_CASE("interpolation is exact on data multilinear in the grid coordinates") {
  for (bool uniform : {true, false}) {
    const BrdfTable table = multilinear_table(uniform);
    const TableInterpolator interpolator(table);
    const double theta_max = table.grid->theta_i.back();
    const double phi_i_max = table.grid->phi_i.back();
    const double phi_o_max = table.grid->phi_o.back();
    int checked = 0;
    for (int a = 0; a <= 7; ++a)
      for (int b = 0; b <= 5; ++b)
        for (int c = 0; c <= 6; ++c)
          for (int d = 0; d <= 5; ++d) {
            // Stay inside [first, last] on phi: a function linear in phi is not periodic, so
            // the wrap cell is tested separately below.
            const double ti = theta_max * a / 7.0, pi_ = phi_i_max * b / 5.0;
            const double to = 1.2 * c / 6.0, po = phi_o_max * d / 5.0;
            const auto value = interpolator.evaluate_angles(ti, pi_, to, po);
            REQUIRE(value);
            const Rgb expected = multilinear(ti, pi_, to, po);
            for (int ch = 0; ch < 3; ++ch)
              CHECK((*value)[ch] == Approx(expected[ch]).epsilon(1e-12));
            ++checked;
          }
    CHECK(checked == 8 * 6 * 7 * 6);
  }
}

TEST_CASE("the phi axes wrap between the last azimuth and 2 pi") {
  BrdfTable table = multilinear_table(true);
  // Replace the values by a function of phi_o only that is linear on the wrap cell
  // [7/8 * 2 pi, 2 pi]: value = phi_o on nodes, except node 0 which stands for 2 pi.
  for (BrdfSample& s : table.samples) {
    const double v = s.phi_o == 0.0 ? kTwoPi : s.phi_o;
    s.value = {v, v, v};
  }
  const TableInterpolator interpolator(table);
  const double phi = 0.95 * kTwoPi;
  const auto value = interpolator.evaluate_angles(0.3, 0.0, 0.3, phi);
  REQUIRE(value);
  CHECK((*value)[0] == Approx(phi).epsilon(1e-12));
  // Just below 0 wraps to just below 2 pi: the same cell.
  const auto negative = interpolator.evaluate_angles(0.3, 0.0, 0.3, phi - kTwoPi);
  REQUIRE(negative);
  CHECK((*negative)[0] == Approx(phi).epsilon(1e-12));
}

TEST_CASE("outside the measured theta range there is no data unless clamping is on") {
  const Lambert lambert({0.3, 0.3, 0.3});
  const BrdfTable table = sample_table(lambert);  // UTIA grid: theta <= 75 deg
  const TableInterpolator plain(table);
  InterpolatorOptions clamp;
  clamp.clamp_theta_to_edge = true;
  const TableInterpolator clamped(table, clamp);
  const Vec3 inside = direction_from_spherical(degrees_to_radians(75.0), 0.3);
  const Vec3 outside = direction_from_spherical(degrees_to_radians(80.0), 0.3);
  const Vec3 normal{0.0, 0.0, 1.0};
  CHECK(plain.evaluate(inside, normal));  // the edge itself is in the domain (tolerance)
  CHECK_FALSE(plain.evaluate(outside, normal));
  CHECK_FALSE(plain.evaluate(normal, outside));
  CHECK_FALSE(plain.evaluate(normal, Vec3{1.0, 0.0, 0.0}));  // on the horizon
  CHECK_FALSE(plain.evaluate_angles(std::numeric_limits<double>::quiet_NaN(), 0, 0, 0));
  const auto edge = clamped.evaluate(outside, normal);
  REQUIRE(edge);
  CHECK((*edge)[0] == Approx(0.3 / kPi));
}

TEST_CASE(
    "a missing corner with non-zero weight gives no data and zero-weight corners are ignored") {
  const Lambert lambert({0.3, 0.3, 0.3});
  MissingMask mask;
  mask.azimuth_gaps.push_back({30.0, 31.0, GapTarget::outgoing});  // phi_o = 30 deg is missing
  const BrdfTable table = sample_table(lambert, SynthGrid::utia(), mask);
  const TableInterpolator interpolator(table);
  const double t = degrees_to_radians(30.0);
  CHECK_FALSE(interpolator.evaluate_angles(t, 0.0, t, degrees_to_radians(29.0)));
  CHECK_FALSE(interpolator.evaluate_angles(t, 0.0, t, degrees_to_radians(30.0)));
  // Exactly on the neighbouring node 22.5 deg and in the cell [15, 22.5]: fine.
  const auto node = interpolator.evaluate_angles(t, 0.0, t, degrees_to_radians(22.5));
  REQUIRE(node);
  CHECK((*node)[1] == Approx(0.3 / kPi));
  CHECK(interpolator.evaluate_angles(t, 0.0, t, degrees_to_radians(18.0)));
}

TEST_CASE("the interpolator reproduces grid nodes and refuses scattered tables") {
  GgxParameters p;
  p.alpha_x = 0.3;
  p.alpha_y = 0.2;
  const AnisotropicGgx ggx(p);
  const BrdfTable table = sample_table(ggx, SynthGrid::regular(15.0, 75.0, 30.0));
  const TableInterpolator interpolator(table);
  for (std::size_t i = 0; i < table.size(); i += 37) {
    const BrdfSample& s = table.samples[i];
    const auto value = interpolator.evaluate(direction_from_spherical(s.theta_i, s.phi_i),
                                             direction_from_spherical(s.theta_o, s.phi_o));
    REQUIRE(value);
    CHECK((*value)[0] == Approx(s.value[0]).epsilon(1e-9));
  }
  BrdfTable scattered = table;
  scattered.grid.reset();
  CHECK_THROWS_AS(TableInterpolator(scattered), InvalidArgument);
}

namespace {

/// An isotropic GGX (alpha_x = alpha_y) on a goniometer layout: one phi_i = 180 deg, theta_o = 0
/// only at phi_o = 0, gridded (the other theta_o = 0 nodes are missing).
BrdfTable goniometer_table(const BrdfFunction& truth, double theta_step, double phi_step) {
  BrdfTable table =
      sample_table(truth, SynthGrid::instrument({0, 20, 40, 60}, {180}, theta_step, phi_step));
  REQUIRE(grid_if_regular(table));
  return table;
}

GgxParameters isotropic_gloss() {
  GgxParameters p;
  p.alpha_x = p.alpha_y = 0.3;
  p.rho_d = {0.2, 0.2, 0.2};
  return p;
}

}  // namespace

TEST_CASE("a table with one phi_i is evaluated by rotating the query onto its plane") {
  const AnisotropicGgx truth(isotropic_gloss());
  const BrdfTable table = goniometer_table(truth, 2.0, 5.0);
  REQUIRE(table.grid->phi_i.size() == 1);
  const TableInterpolator interpolator(table);
  CHECK(interpolator.single_incidence_azimuth());
  // Incidence at the measured theta_i (20 deg) but any azimuth: the value must follow the
  // isotropic truth, which only depends on phi_o - phi_i.
  std::size_t compared = 0;
  for (double phi_i_deg : {0.0, 37.0, 90.0, 180.0, 301.0}) {
    for (double theta_o_deg : {10.0, 20.0, 35.0}) {
      for (double delta_deg : {0.0, 30.0, 180.0, 250.0}) {
        const Vec3 k1 = direction_from_spherical(degrees_to_radians(20.0), degrees_to_radians(phi_i_deg));
        const Vec3 k2 = direction_from_spherical(degrees_to_radians(theta_o_deg),
                                                 degrees_to_radians(phi_i_deg + delta_deg));
        const auto value = interpolator.evaluate(k1, k2);
        const auto expected = truth.evaluate(k1, k2);
        REQUIRE(value);
        REQUIRE(expected);
        // Interpolation error of a 2 x 5 deg grid on a lobe of alpha 0.3: a few percent.
        CHECK((*value)[0] == Approx((*expected)[0]).epsilon(0.05));
        ++compared;
      }
    }
  }
  CHECK(compared == 60);
}

TEST_CASE("missing pole nodes at theta_o = 0 are filled from the measured one") {
  const AnisotropicGgx truth(isotropic_gloss());
  const BrdfTable table = goniometer_table(truth, 10.0, 30.0);
  REQUIRE(table.missing_count() > 0);  // theta_o = 0 is measured at phi_o = 0 only
  for (const BrdfSample& s : table.samples) {
    if (s.missing) REQUIRE(s.theta_o == 0.0);
  }
  const TableInterpolator interpolator(table);
  // Near the normal, between azimuth nodes: every corner at theta_o = 0 is the same direction.
  const double pi_table = table.grid->phi_i.front();
  const auto near_normal = interpolator.evaluate_angles(degrees_to_radians(40.0), pi_table,
                                                        degrees_to_radians(3.0),
                                                        degrees_to_radians(75.0));
  REQUIRE(near_normal);
  const auto at_normal =
      interpolator.evaluate_angles(degrees_to_radians(40.0), pi_table, 0.0, degrees_to_radians(200.0));
  REQUIRE(at_normal);
  const auto measured = truth.evaluate(direction_from_spherical(degrees_to_radians(40.0), pi_table),
                                       Vec3{0.0, 0.0, 1.0});
  CHECK((*at_normal)[0] == Approx((*measured)[0]).epsilon(1e-12));
}

TEST_CASE("renormalize and nearest survive dropout where strict leaves holes") {
  const Lambert lambert({0.3, 0.3, 0.3});
  MissingMask mask;
  mask.dropout_fraction = 0.1;
  const BrdfTable table = sample_table(lambert, SynthGrid::regular(15.0, 75.0, 15.0), mask, {}, 7);
  REQUIRE(table.missing_count() > table.size() / 20);
  InterpolatorOptions renormalize, nearest;
  renormalize.corners = CornerRule::renormalize;
  nearest.corners = CornerRule::nearest;
  const TableInterpolator strict_interp(table);
  const TableInterpolator renormalize_interp(table, renormalize);
  const TableInterpolator nearest_interp(table, nearest);
  std::size_t queries = 0, strict_holes = 0, lenient_holes = 0;
  for (double ti = 1.0; ti < 75.0; ti += 7.3) {
    for (double pi = 3.0; pi < 360.0; pi += 41.0) {
      for (double to = 2.0; to < 75.0; to += 9.1) {
        for (double po = 5.0; po < 360.0; po += 37.0) {
          const double a[4] = {degrees_to_radians(ti), degrees_to_radians(pi),
                               degrees_to_radians(to), degrees_to_radians(po)};
          ++queries;
          if (!strict_interp.evaluate_angles(a[0], a[1], a[2], a[3])) ++strict_holes;
          const auto r = renormalize_interp.evaluate_angles(a[0], a[1], a[2], a[3]);
          const auto n = nearest_interp.evaluate_angles(a[0], a[1], a[2], a[3]);
          REQUIRE(static_cast<bool>(r) == static_cast<bool>(n));
          if (!r) {
            ++lenient_holes;
            continue;
          }
          // A constant table stays constant under any convex blend of its present corners.
          CHECK((*r)[0] == Approx(0.3 / kPi).epsilon(1e-12));
          CHECK((*n)[1] == Approx(0.3 / kPi).epsilon(1e-12));
        }
      }
    }
  }
  INFO(queries << " queries, strict holes " << strict_holes << ", lenient " << lenient_holes);
  // 16 corners at 10% dropout: most cells have a missing corner, almost none have all 16.
  CHECK(strict_holes > queries / 2);
  CHECK(lenient_holes == 0);
  CHECK(parse_corner_rule("renormalize") == CornerRule::renormalize);
  CHECK(std::string(to_string(CornerRule::nearest)) == "nearest");
  CHECK_THROWS_AS(parse_corner_rule("linear"), InvalidArgument);
}

TEST_CASE("renormalize blends the present corners with their relative weights") {
  // Two nodes along phi_o, one of the four theta_o neighbours missing: a query between them
  // renormalises over the present ones, so linear data stays linear where both ends exist.
  RegularGrid grid;
  grid.theta_i = {0.5};
  grid.phi_i = {0.0};
  grid.theta_o = {0.2, 0.6};
  grid.phi_o = {0.0, kPi};
  BrdfTable table;
  for (double c : grid.theta_o)
    for (double d : grid.phi_o) {
      BrdfSample s;
      s.theta_i = 0.5;
      s.theta_o = c;
      s.phi_o = d;
      s.value = {c + d, c + d, c + d};
      table.samples.push_back(s);
    }
  table.samples[3].missing = true;  // theta_o 0.6, phi_o pi
  table.samples[3].value = {NAN, NAN, NAN};
  table.grid = grid;
  InterpolatorOptions options;
  options.corners = CornerRule::renormalize;
  const TableInterpolator interpolator(table, options);
  // Weights: theta_o 0.2 -> 0.75, 0.6 -> 0.25; phi_o 0 -> 0.5, pi -> 0.5. Present: (0.2, 0),
  // (0.2, pi), (0.6, 0) with weights 0.375, 0.375, 0.125.
  const auto value = interpolator.evaluate_angles(0.5, 0.0, 0.3, kPi / 2.0);
  REQUIRE(value);
  const double expected = (0.375 * 0.2 + 0.375 * (0.2 + kPi) + 0.125 * 0.6) / 0.875;
  CHECK((*value)[0] == Approx(expected).epsilon(1e-12));
  CHECK_FALSE(TableInterpolator(table).evaluate_angles(0.5, 0.0, 0.3, kPi / 2.0));
}

TEST_CASE("between measured incidences the mirror rule follows the peak that linear splits") {
  // A glossy GGX measured at theta_i 0, 20, 40, 60 deg (one phi_i, 1 x 5 deg outgoing steps):
  // at theta_i = 30 deg the peak lies between the slices. Linear in theta_i blends the 20 and
  // 40 deg slices at the query's theta_o, both off their own peaks; the mirror rule reads each at
  // the query's offset from its mirror direction.
  GgxParameters p;
  p.alpha_x = p.alpha_y = 0.12;
  p.rho_d = {0.1, 0.1, 0.1};
  const AnisotropicGgx truth(p);
  const BrdfTable table = goniometer_table(truth, 1.0, 5.0);
  InterpolatorOptions mirror_options;
  mirror_options.incidence = IncidenceRule::mirror;
  const TableInterpolator linear(table), mirror(table, mirror_options);
  double linear_sq = 0.0, mirror_sq = 0.0;
  int compared = 0;
  for (double theta_i_deg : {10.0, 30.0, 50.0}) {
    const Vec3 k1 = direction_from_spherical(degrees_to_radians(theta_i_deg), kPi);
    for (double offset_deg : {-6.0, -3.0, 0.0, 3.0, 6.0}) {
      const Vec3 k2 = direction_from_spherical(degrees_to_radians(theta_i_deg + offset_deg), 0.0);
      const double expected = (*truth.evaluate(k1, k2))[0];
      const auto a = linear.evaluate(k1, k2), b = mirror.evaluate(k1, k2);
      REQUIRE(a);
      REQUIRE(b);
      linear_sq += std::pow(std::log((*a)[0] / expected), 2);
      mirror_sq += std::pow(std::log((*b)[0] / expected), 2);
      ++compared;
    }
  }
  const double linear_log = std::sqrt(linear_sq / compared), mirror_log = std::sqrt(mirror_sq / compared);
  INFO("log RMS near the mirror direction: linear " << linear_log << ", mirror " << mirror_log);
  // Linear misses the peak by about half (0.49); the mirror rule by 3-7 % at 10 and 30 deg and
  // 20-30 % between 40 and 60 deg, where the peak itself grows and narrows towards grazing
  // (log RMS 0.14).
  CHECK(linear_log > 0.4);
  CHECK(mirror_log < 0.16);
  CHECK(mirror_log < 0.35 * linear_log);
  // At a measured incidence both rules read the slice itself.
  const Vec3 k1 = direction_from_spherical(degrees_to_radians(40.0), kPi);
  for (double theta_o_deg : {30.0, 40.0, 47.0}) {
    const Vec3 k2 = direction_from_spherical(degrees_to_radians(theta_o_deg), degrees_to_radians(12.0));
    CHECK((*mirror.evaluate(k1, k2))[1] == Approx((*linear.evaluate(k1, k2))[1]).epsilon(1e-12));
  }
  CHECK(parse_incidence_rule("mirror") == IncidenceRule::mirror);
  CHECK_THROWS_AS(parse_incidence_rule("cubic"), InvalidArgument);
}
