// Grouping of bit-identical directions (math/equal_directions.h).
#include <catch2/catch.hpp>

#include <cmath>
#include <limits>

#include "math/equal_directions.h"
#include "synth/sample_table.h"
#include "math/conventions.h"

using namespace brdfmap;

TEST_CASE("equal directions: groups are numbered in order of first appearance", "[math]") {
  const std::vector<Vec3> d = {{0, 0, 1}, {0.6, 0, 0.8}, {0, 0, 1}, {0.6, 0, 0.8}, {0, 0.6, 0.8}};
  const DirectionGroups g = group_equal_directions(d);
  CHECK(g.count == 3);
  CHECK(g.group == std::vector<int>{0, 1, 0, 1, 2});
}

TEST_CASE("equal directions: only bit-identical directions share a group", "[math]") {
  const double x = 0.6;
  const double next = std::nextafter(x, 1.0);
  const std::vector<Vec3> d = {{x, 0, 0.8}, {next, 0, 0.8}, {-0.0, 0, 1}, {0.0, 0, 1}};
  const DirectionGroups g = group_equal_directions(d);
  CHECK(g.count == 3);
  CHECK(g.group[0] != g.group[1]);
  CHECK(g.group[2] == g.group[3]);  // -0 == +0
}

TEST_CASE("equal directions: NaN directions stand alone", "[math]") {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const std::vector<Vec3> d = {{nan, 0, 1}, {nan, 0, 1}, {0, 0, 1}};
  const DirectionGroups g = group_equal_directions(d);
  CHECK(g.count == 3);
}

TEST_CASE("equal directions: reciprocal pairs of a regular table share their half vector", "[math]") {
  // theta 0..75 by 15, phi by 7.5: 241 distinct directions (every phi at the normal is one).
  const SynthGrid grid = SynthGrid::utia();
  std::vector<Vec3> directions;
  for (double ti : grid.regular_grid->theta_i)
    for (double pi : grid.regular_grid->phi_i) directions.push_back(direction_from_spherical(ti, pi));
  const DirectionGroups distinct = group_equal_directions(directions);
  CHECK(distinct.count == 241);
  std::vector<Vec3> half_vectors;
  for (const Vec3& a : directions)
    for (const Vec3& b : directions) half_vectors.push_back(half_vector(a, b));
  const DirectionGroups groups = group_equal_directions(half_vectors);
  // (a, b) and (b, a) give the same bits (a + b == b + a in floating point): at most
  // n (n + 1) / 2 distinct half vectors over the n distinct directions, a few fewer where two
  // pairs sum to the same bits (29,062 of 29,161 here).
  CHECK(groups.count <= 241 * 242 / 2);
  CHECK(groups.count >= 29000);
}
