// The cache of outgoing directions (math/outgoing_direction.h): the same bits as
// direction_from_spherical for every sample, whether the angles repeat, differ by a sign of zero
// or an ulp, fill the cache past its growth or past the number of pairs it keeps.
#include <catch2/catch.hpp>

#include <cmath>
#include <cstring>
#include <utility>
#include <vector>

#include "math/conventions.h"
#include "math/outgoing_direction.h"

using namespace brdfmap;

namespace {

bool same_bits(const Vec3& a, const Vec3& b) { return std::memcmp(&a, &b, sizeof a) == 0; }

}  // namespace

TEST_CASE("outgoing direction: repeated, signed-zero and one-ulp angles get their own bits", "[math]") {
  const double phi = 1.25;
  const std::vector<std::pair<double, double>> angles = {
      {0.5, phi}, {0.7, 0.1}, {0.5, phi}, {0.5, std::nextafter(phi, 2.0)}, {0.0, kPi}, {-0.0, kPi},
      {0.3, 0.0}, {0.3, -0.0}, {0.7, 0.1}, {0.5, phi}, {-0.0, kPi}};
  OutgoingDirection outgoing;
  for (const auto& [theta, azimuth] : angles) {
    CHECK(same_bits(outgoing.at(theta, azimuth), direction_from_spherical(theta, azimuth)));
  }
}

TEST_CASE("outgoing direction: a table's grid read incidence after incidence, and one that never repeats",
          "[math]") {
  // 3000 distinct outgoing directions (the cache grows three times) read 4 times over, then
  // 70,000 distinct ones (past the pairs it keeps: those are computed per sample).
  OutgoingDirection outgoing;
  int mismatches = 0;
  for (int pass = 0; pass < 4; ++pass) {
    for (int k = 0; k < 3000; ++k) {
      const double theta = 1.5 * (k % 60) / 60.0, phi = kTwoPi * (k / 60) / 50.0;
      if (!same_bits(outgoing.at(theta, phi), direction_from_spherical(theta, phi))) ++mismatches;
    }
  }
  for (int k = 0; k < 70000; ++k) {
    const double theta = 1.5 * k / 70000.0, phi = 0.001 * k;
    if (!same_bits(outgoing.at(theta, phi), direction_from_spherical(theta, phi))) ++mismatches;
  }
  for (int k = 0; k < 3000; k += 7) {
    const double theta = 1.5 * (k % 60) / 60.0, phi = kTwoPi * (k / 60) / 50.0;
    if (!same_bits(outgoing.at(theta, phi), direction_from_spherical(theta, phi))) ++mismatches;
  }
  CHECK(mismatches == 0);
}
