// The model side: constrained mixtures, quadrature, shadowing normalisers and FittedBrdf.
#include <catch2/catch.hpp>

#include <cmath>

#include "fit_test_support.h"
#include "math/constrained_gmm.h"
#include "math/errors.h"
#include "math/quadrature.h"
#include "model/fitted_brdf.h"
#include "model/reconstruct_table.h"

using namespace brdfmap;

TEST_CASE("constrained mixtures integrate to one, wrapped ones over their period", "[model]") {
  ConstrainedGmm plain{{0.2, 0.5, 0.3}, -0.3, 0.2, 0.0};
  ConstrainedGmm wrapped{{0.1, 0.6, 0.3}, 5.5, 0.9, kPi};
  double sum_plain = 0.0, sum_wrapped = 0.0;
  const int n = 20000;
  for (int i = 0; i < n; ++i) {
    sum_plain += plain.density(-5.0 + 10.0 * (i + 0.5) / n) * (10.0 / n);
    sum_wrapped += wrapped.density(kPi * (i + 0.5) / n) * (kPi / n);
  }
  CHECK(sum_plain == Approx(1.0).epsilon(1e-6));
  CHECK(sum_wrapped == Approx(1.0).epsilon(1e-6));
  // Periodicity of the wrapped mixture.
  CHECK(wrapped.density(0.3) == Approx(wrapped.density(0.3 + kPi)).epsilon(1e-12));
}

TEST_CASE("hemisphere quadrature integrates 1 and cos exactly enough", "[model]") {
  const auto nodes = hemisphere_quadrature(64, 64);
  double area = 0.0, projected = 0.0;
  for (const auto& q : nodes) {
    area += q.weight;
    projected += q.weight * q.direction.z;
  }
  CHECK(area == Approx(kTwoPi).epsilon(1e-3));
  CHECK(projected == Approx(kPi).epsilon(1e-3));
}

TEST_CASE("shadowing table: g(n) = <h.n>, table matches direct quadrature", "[model]") {
  for (const FitParameters& p : {test::disk_model_parameters(), test::separable_model_parameters()}) {
    const MicrofacetDensity density(p.lobes[0]);
    const ShadowingTable table(density);
    const auto nodes = hemisphere_quadrature(64, 64);
    CHECK(table.g(Vec3{0, 0, 1}) == Approx(table.mean_cosine()).epsilon(1e-9));
    for (const Vec3& k : test::random_directions(200, 3)) {
      const double direct = ShadowingTable::direct_g(density, nodes, k);
      CHECK(table.g(k) == Approx(direct).epsilon(0.01).margin(1e-3 * table.mean_cosine()));
    }
  }
}

TEST_CASE("FittedBrdf is reciprocal, non-negative and finite everywhere", "[model]") {
  for (const FitParameters& p : {test::disk_model_parameters(), test::separable_model_parameters()}) {
    const FittedBrdf brdf(p);
    const FittedBrdf reference(p, ShadowingEvaluation::direct);
    const auto dirs = test::random_directions(400, 11);
    for (std::size_t i = 0; i + 1 < dirs.size(); i += 2) {
      const auto f12 = brdf.evaluate(dirs[i], dirs[i + 1]);
      const auto f21 = brdf.evaluate(dirs[i + 1], dirs[i]);
      REQUIRE(f12);
      REQUIRE(f21);
      for (int c = 0; c < 3; ++c) {
        REQUIRE(std::isfinite((*f12)[c]));
        REQUIRE((*f12)[c] >= 0.0);
        CHECK((*f12)[c] == Approx((*f21)[c]).epsilon(1e-12));
        // The diffuse floor is always there.
        CHECK((*f12)[c] >= p.rho_d[c] / kPi * (1.0 - 1e-12));
      }
      if (i % 20 == 0) {
        const auto exact = reference.evaluate(dirs[i], dirs[i + 1]);
        for (int c = 0; c < 3; ++c) CHECK((*f12)[c] == Approx((*exact)[c]).epsilon(0.03));
      }
    }
    // Below the horizon: zero, not NaN.
    const auto below = brdf.evaluate(Vec3{0, 0, 1}, Vec3{0.6, 0, -0.8});
    REQUIRE(below);
    CHECK((*below)[0] == 0.0);
  }
}

TEST_CASE("FittedBrdf rejects malformed parameters", "[model]") {
  FitParameters p = test::disk_model_parameters();
  p.lobes.push_back(p.lobes[0]);
  CHECK_THROWS_AS(FittedBrdf(p), InvalidArgument);
  p = test::disk_model_parameters();
  p.lobes[0].u.spacing = -1.0;
  CHECK_THROWS_AS(FittedBrdf(p), InvalidArgument);
  p = test::disk_model_parameters();
  p.lobes[0].v.weights[0] = NAN;
  CHECK_THROWS_AS(FittedBrdf(p), InvalidArgument);
}

TEST_CASE("reconstruct_table samples the whole regular grid", "[model]") {
  const FittedBrdf brdf(test::disk_model_parameters());
  const RegularGrid grid = regular_grid(degrees_to_radians(30), kHalfPi, degrees_to_radians(90));
  REQUIRE(grid.theta_i.size() == 4);
  REQUIRE(grid.phi_i.size() == 4);
  const BrdfTable table = reconstruct_table(brdf, grid);
  REQUIRE(table.size() == grid.size());
  CHECK(table.missing_count() == 0);
  const BrdfSample& s = table.samples[grid.index(1, 2, 3, 1)];
  const auto expected = brdf.evaluate(direction_from_spherical(s.theta_i, s.phi_i),
                                      direction_from_spherical(s.theta_o, s.phi_o));
  CHECK(s.value[1] == Approx((*expected)[1]));
  CHECK_THROWS_AS(regular_grid(0.0, 1.0, 1.0), InvalidArgument);
}
