// The samples' distinct directions (fit/sample_directions.h) and the per-sample lobe factors
// computed through them (fit/fit_state.h, LobeModel): the same numbers, bit for bit, as one
// evaluation per sample, for the closed-form normalisers and the tabulated ones.
#include <catch2/catch.hpp>

#include <cmath>
#include <cstring>
#include <vector>

#include "fit/fit_state.h"
#include "fit/lobe_axes.h"
#include "fit/sample_directions.h"
#include "fit/sample_preparation.h"
#include "math/equal_directions.h"
#include "synth/analytic_brdfs.h"
#include "synth/sample_table.h"

using namespace brdfmap;

namespace {

bool same_bits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }

bool same_bits(const Vec3& a, const Vec3& b) { return same_bits(a.x, b.x) && same_bits(a.y, b.y) && same_bits(a.z, b.z); }

std::vector<PreparedSample> utia_samples() {
  GgxParameters p;
  p.alpha_x = 0.3;
  p.alpha_y = 0.1;
  return prepare_samples(sample_table(AnisotropicGgx(p), SynthGrid::utia())).samples;
}

/// The samples whose per-sample and grouped factors differ in any bit.
int differing_factors(const LobeModel& model, const std::vector<PreparedSample>& samples,
                      const SampleDirections& directions) {
  const std::vector<double> inverse = model.inverse_factors(samples, directions);
  const std::vector<double> factors = model.lobe_factors(samples, directions);
  int differing = 0;
  for (std::size_t i = 0; i < samples.size(); ++i) {
    if (!same_bits(inverse[i], model.inverse_factor(samples[i])) ||
        !same_bits(factors[i], model.lobe_factor(samples[i]))) {
      ++differing;
    }
  }
  return differing;
}

}  // namespace

TEST_CASE("sample directions: every sample's group holds its own direction, bit for bit", "[fit]") {
  const std::vector<PreparedSample> samples = utia_samples();
  const SampleDirections d = sample_directions(samples);
  REQUIRE(d.h.of_sample.size() == samples.size());
  // A UTIA table repeats its directions: 241 distinct of each, ~29,000 half vectors.
  CHECK(d.k1.directions.size() < 300);
  CHECK(d.k2.directions.size() < 300);
  CHECK(d.h.directions.size() < samples.size() / 2);
  int wrong = 0;
  for (std::size_t i = 0; i < samples.size(); ++i) {
    wrong += same_bits(d.k1.directions[d.k1.of_sample[i]], samples[i].k1) ? 0 : 1;
    wrong += same_bits(d.k2.directions[d.k2.of_sample[i]], samples[i].k2) ? 0 : 1;
    wrong += same_bits(d.h.directions[d.h.of_sample[i]], samples[i].h) ? 0 : 1;
  }
  CHECK(wrong == 0);
}

TEST_CASE("sample directions: signed zeros are kept apart bit for bit", "[fit][math]") {
  const std::vector<Vec3> d = {{-0.0, 0.0, 1.0}, {0.0, 0.0, 1.0}, {-0.0, 0.0, 1.0}};
  CHECK(group_equal_directions(d).count == 1);
  const DirectionGroups exact = group_equal_directions(d, SignedZeros::distinct);
  CHECK(exact.count == 2);
  CHECK(exact.group == std::vector<int>{0, 1, 0});
}

TEST_CASE("sample directions: grouped lobe factors equal the per-sample ones bit for bit", "[fit]") {
  const std::vector<PreparedSample> samples = utia_samples();
  const SampleDirections directions = sample_directions(samples);
  LobeModel model;
  SECTION("before the first fit (no lobe)") { CHECK(differing_factors(model, samples, directions) == 0); }
  SECTION("a GGX lobe (closed-form g)") {
    model.lobe.emplace(ggx_lobe(0.3, 0.12, 0.4));
    REQUIRE(model.lobe->shadowing().closed_form());
    CHECK(differing_factors(model, samples, directions) == 0);
  }
  SECTION("a Student-t lobe (closed-form g with its tail table)") {
    DensityParameters p = ggx_lobe(0.25, 0.25, 0.0);
    p.profile_beta = 1.3;
    p.profile_nu = 7.0;
    model.lobe.emplace(p);
    CHECK(differing_factors(model, samples, directions) == 0);
  }
  SECTION("a mixture profile (tabulated g)") {
    DensityParameters p = ggx_lobe(0.2, 0.35, 1.0);
    p.profile = ProfileShape::mixture;
    p.u = {{0.5, 0.3, 0.2}, 0.0, 0.2, 0.0};
    model.lobe.emplace(p);
    REQUIRE_FALSE(model.lobe->shadowing().closed_form());
    CHECK(differing_factors(model, samples, directions) == 0);
  }
  SECTION("directions of other samples: per sample") {
    model.lobe.emplace(ggx_lobe(0.3, 0.12, 0.4));
    const std::vector<PreparedSample> fewer(samples.begin(), samples.begin() + 100);
    CHECK(differing_factors(model, fewer, directions) == 0);
  }
}

TEST_CASE("sample directions: samples placed once per distinct half vector land where they did", "[fit]") {
  std::vector<PreparedSample> samples = utia_samples();
  const SampleDirections directions = sample_directions(samples);
  for (const DistributionGrid& grid : {make_separable_grid(72, 64, kTwoPi),
                                       make_rotated_grid(DensityForm::slope_space, 72, 64, 0.3)}) {
    std::vector<PreparedSample> each = samples, grouped = samples;
    place_samples(grid, each);
    place_samples(grid, grouped, &directions.h);
    int differing = 0;
    for (std::size_t i = 0; i < samples.size(); ++i) {
      differing += each[i].cell == grouped[i].cell && same_bits(each[i].value_factor, grouped[i].value_factor) ? 0 : 1;
    }
    CHECK(differing == 0);
  }
}

TEST_CASE("sample directions: the folded half-vector groups are group_equal_directions' own", "[fit]") {
  std::vector<PreparedSample> samples = utia_samples();
  // Normal incidence and exitance give h with -0 and +0 components: they fold together.
  REQUIRE(samples.size() > 10);
  samples[3].h = {-0.0, 0.0, 1.0};
  samples[7].h = {0.0, -0.0, 1.0};
  samples[9].h = {0.0, 0.0, 1.0};
  const SampleDirections directions = sample_directions(samples);
  std::vector<Vec3> h;
  for (const PreparedSample& s : samples) h.push_back(s.h);
  const DirectionGroups expected = group_equal_directions(h);
  CHECK(directions.h_folded.count == expected.count);
  CHECK(directions.h_folded.group == expected.group);
  CHECK(directions.h.directions.size() > static_cast<std::size_t>(expected.count) - 1);
}

TEST_CASE("sample directions: the lobe axes from the fit's groups equal those found alone", "[fit][elliptical]") {
  std::vector<PreparedSample> samples = utia_samples();
  // Half vectors the search leaves out (near the horizon), some repeated, so the used ones are
  // renumbered.
  const Vec3 grazing = direction_from_spherical(degrees_to_radians(87.0), 0.4);
  for (std::size_t i : {5u, 17u, 300u, 301u}) samples[i].h = grazing;
  const SampleDirections directions = sample_directions(samples);
  std::vector<Vec3> h;
  std::vector<double> p;
  for (const PreparedSample& s : samples) {
    h.push_back(s.h);
    p.push_back(s.value[0] * 4.0 * s.k1.z * s.k2.z);  // a density estimate up to scale
  }
  p[40] = std::nan("");  // left out too
  const LobeAxes alone = estimate_lobe_axes(h, p, 0.2, true);
  const LobeAxes grouped = estimate_lobe_axes(h, p, 0.2, true, &directions.h_folded);
  CHECK(grouped.phi0 == alone.phi0);
  CHECK(grouped.alpha_x == alone.alpha_x);
  CHECK(grouped.alpha_y == alone.alpha_y);
  CHECK(grouped.unexplained_isotropic == alone.unexplained_isotropic);
  CHECK(grouped.unexplained_anisotropic == alone.unexplained_anisotropic);
}
