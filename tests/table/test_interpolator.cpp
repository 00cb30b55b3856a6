// TableInterpolator: exactness on multilinear data, the no-data rule, edge clamping, wrap.
#include <catch2/catch.hpp>
#include <cmath>
#include <limits>

#include "math/errors.h"
#include "synth/analytic_brdfs.h"
#include "synth/sample_table.h"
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
  for (double a : grid.theta_i)
    for (double b : grid.phi_i)
      for (double c : grid.theta_o)
        for (double d : grid.phi_o) {
          BrdfSample s;
          s.theta_i = a;
          s.phi_i = b;
          s.theta_o = c;
          s.phi_o = d;
          s.value = multilinear(a, b, c, d);
          table.samples.push_back(s);
        }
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
