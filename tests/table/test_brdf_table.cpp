#include <catch2/catch.hpp>
#include <cmath>

#include "table/brdf_table.h"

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
