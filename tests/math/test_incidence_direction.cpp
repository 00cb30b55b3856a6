// The run cache of incident directions (math/incidence_direction.h): the same bits as
// direction_from_spherical for every sample, whatever the order of the angles.
#include <catch2/catch.hpp>

#include <cmath>
#include <cstring>
#include <utility>
#include <vector>

#include "math/conventions.h"
#include "math/incidence_direction.h"

using namespace brdfmap;

TEST_CASE("incidence direction: every sample gets direction_from_spherical's bits", "[math]") {
  // Runs, a return to an earlier incidence, -0 against +0 (cos(-0) == cos(0) but sin differs in
  // sign) and phi one ulp apart.
  const double phi = 1.25;
  const std::vector<std::pair<double, double>> angles = {
      {0.5, phi}, {0.5, phi}, {0.5, std::nextafter(phi, 2.0)}, {0.0, kPi}, {-0.0, kPi},
      {0.5, phi}, {1.2, -0.3}, {1.2, -0.3}, {1.2, -0.3}};
  IncidenceDirection incidence;
  for (const auto& [theta, azimuth] : angles) {
    const Vec3 expected = direction_from_spherical(theta, azimuth);
    const Vec3 got = incidence.at(theta, azimuth);
    CHECK(std::memcmp(&got, &expected, sizeof got) == 0);
    const double cosine = std::cos(theta);
    const double cached = incidence.cos_theta();
    CHECK(std::memcmp(&cached, &cosine, sizeof cosine) == 0);
  }
}
