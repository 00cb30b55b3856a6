// Grouping of bit-identical directions (math/equal_directions.h).
#include <catch2/catch.hpp>

#include <array>
#include <cmath>
#include <limits>
#include <map>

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

TEST_CASE("equal directions: the same groups as a search by value, on a table of half vectors", "[math]") {
  // Every direction of the UTIA grid against every other, with each half vector repeated and
  // negated zeros mixed in: the grouping must match an ordered search over the components.
  const SynthGrid grid = SynthGrid::utia();
  std::vector<Vec3> directions;
  for (double ti : grid.regular_grid->theta_i)
    for (double pi : grid.regular_grid->phi_i) directions.push_back(direction_from_spherical(ti, pi));
  std::vector<Vec3> half_vectors;
  for (const Vec3& a : directions)
    for (const Vec3& b : directions) half_vectors.push_back(half_vector(a, b));
  half_vectors.push_back({-0.0, 0.0, 1.0});
  half_vectors.push_back({0.0, -0.0, 1.0});
  const DirectionGroups groups = group_equal_directions(half_vectors);
  std::map<std::array<double, 3>, int> first;
  std::vector<int> expected;
  for (const Vec3& h : half_vectors) {
    // +0 for -0: the map compares values, so they are one key already.
    const auto inserted = first.emplace(std::array<double, 3>{h.x, h.y, h.z}, static_cast<int>(first.size()));
    expected.push_back(inserted.first->second);
  }
  CHECK(groups.count == static_cast<int>(first.size()));
  CHECK(groups.group == expected);
}
