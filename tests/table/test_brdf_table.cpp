#include <catch2/catch.hpp>
#include <cmath>

#include "table/brdf_table.h"
#include "table/table_summary.h"

using namespace brdfmap;

TEST_CASE("observed_count counts the samples not marked missing") {
  BrdfTable table;
  table.samples.resize(5);
  table.samples[1].missing = true;
  table.samples[3].missing = true;
  CHECK(table.observed_count() == 3);
  CHECK(table.missing_count() == 2);
}

TEST_CASE("direction_from_spherical and spherical_from_direction are inverse") {
  for (double theta : {0.1, 0.7, 1.3}) {
    for (double phi : {0.0, 1.0, 3.5, 6.0}) {
      const Spherical s = spherical_from_direction(direction_from_spherical(theta, phi));
      CHECK(s.theta == Approx(theta).margin(1e-12));
      CHECK(s.phi == Approx(phi).margin(1e-12));
    }
  }
}

TEST_CASE("summarize_table reports ranges and counts over observed samples only") {
  BrdfTable table;
  table.samples.resize(4);
  table.samples[0] = {0.1, 0.2, 0.3, 0.4, {1.0, -2.0, 3.0}, false};
  table.samples[1] = {0.5, 6.0, 0.0, 0.1, {0.5, 0.25, -0.125}, false};
  const double nan = std::nan("");
  table.samples[2] = {1.5, 3.0, 1.5, 3.0, {nan, nan, nan}, true};
  table.samples[3] = {0.2, 0.2, 0.2, 0.2, {0.0, 0.0, 0.0}, false};
  const TableSummary s = summarize_table(table);
  CHECK(s.sample_count == 4);
  CHECK(s.observed_count == 3);
  CHECK(s.missing_fraction == 0.25);
  CHECK(s.theta_i.min == 0.1);
  CHECK(s.theta_i.max == 0.5);  // the missing sample at 1.5 does not count
  CHECK(s.phi_i.max == 6.0);
  CHECK(s.value_min[1] == -2.0);
  CHECK(s.value_max[0] == 1.0);
  CHECK(s.negative_count == 2);
  CHECK(s.nan_count == 3);
  CHECK_FALSE(s.gridded);
}
