#include <catch2/catch.hpp>

#include <cmath>
#include <random>
#include <vector>

#include "export_test_support.h"
#include "math/quadrature.h"
#include "sampling/directional_albedo.h"
#include "sampling/specular_lobe_sampler.h"

using namespace brdfmap;

namespace {

/// Pearson's statistic of sampled directions against pdf() over (cos theta_o, phi_o) bins,
/// plus one bin for lost samples; bins expecting fewer than 5 are pooled. Returns the
/// statistic and sets `dof`.
double chi_square(const SpecularLobeSampler& sampler, const Vec3& k1, int samples, int& dof) {
  constexpr int kCosBins = 10, kPhiBins = 24, kSub = 12;
  std::vector<double> observed(kCosBins * kPhiBins + 1, 0.0), expected(observed.size(), 0.0);
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> uniform(0.0, 1.0);
  for (int i = 0; i < samples; ++i) {
    const auto s = sampler.sample(k1, uniform(rng), uniform(rng), uniform(rng));
    if (!s) {
      observed.back() += 1.0;
      continue;
    }
    const Spherical angles = spherical_from_direction(s->k2);
    const int a = std::min(kCosBins - 1, static_cast<int>(std::cos(angles.theta) * kCosBins));
    const int b = std::min(kPhiBins - 1, static_cast<int>(angles.phi / kTwoPi * kPhiBins));
    observed[a * kPhiBins + b] += 1.0;
  }
  double inside = 0.0;
  const double cell = (1.0 / kCosBins) * (kTwoPi / kPhiBins) / (kSub * kSub);
  for (int a = 0; a < kCosBins; ++a) {
    for (int b = 0; b < kPhiBins; ++b) {
      double sum = 0.0;
      for (int x = 0; x < kSub; ++x) {
        const double z = (a + (x + 0.5) / kSub) / kCosBins;
        for (int y = 0; y < kSub; ++y) {
          const double phi = (b + (y + 0.5) / kSub) * kTwoPi / kPhiBins;
          const double r = std::sqrt(1.0 - z * z);
          sum += sampler.pdf(k1, {r * std::cos(phi), r * std::sin(phi), z});
        }
      }
      expected[a * kPhiBins + b] = sum * cell * samples;
      inside += sum * cell;
    }
  }
  expected.back() = std::max(0.0, 1.0 - inside) * samples;
  double statistic = 0.0, pooled_observed = 0.0, pooled_expected = 0.0;
  dof = -1;
  for (std::size_t i = 0; i < observed.size(); ++i) {
    if (expected[i] < 5.0) {
      pooled_observed += observed[i];
      pooled_expected += expected[i];
      continue;
    }
    statistic += (observed[i] - expected[i]) * (observed[i] - expected[i]) / expected[i];
    ++dof;
  }
  if (pooled_expected >= 5.0) {
    statistic += (pooled_observed - pooled_expected) * (pooled_observed - pooled_expected) / pooled_expected;
    ++dof;
  }
  return statistic;
}

}  // namespace

TEST_CASE("sampled directions follow pdf (chi-square)", "[sampling]") {
  const FitParameters anisotropic =
      test::model_with(test::elliptical_lobe(0.3, 0.1, 0.5), {0.1, 0.1, 0.1}, {0.5, 0.5, 0.5});
  const FitParameters isotropic =
      test::model_with(test::elliptical_lobe(0.2, 0.2, 0.0), {0.1, 0.1, 0.1}, {0.5, 0.5, 0.5});
  FitParameters per_channel = anisotropic;
  per_channel.lobes = {test::elliptical_lobe(0.2, 0.2, 0.0), test::elliptical_lobe(0.4, 0.1, 1.0),
                       test::elliptical_lobe(0.1, 0.3, -0.7)};
  for (const FitParameters& parameters : {anisotropic, isotropic, per_channel}) {
    const FittedBrdf brdf(parameters);
    const SpecularLobeSampler sampler(brdf);
    for (double theta : {0.2, 0.8, 1.3}) {
      const Vec3 k1 = direction_from_spherical(theta, 0.3);
      int dof = 0;
      const double statistic = chi_square(sampler, k1, 200000, dof);
      INFO("theta_i " << theta << ": chi2 " << statistic << " with " << dof << " dof");
      REQUIRE(dof > 20);
      // Five standard deviations of the chi-square distribution above its mean.
      CHECK(statistic < dof + 5.0 * std::sqrt(2.0 * dof));
    }
  }
}

TEST_CASE("the half-vector pdf is p(h) (h.n) / <h.n> and integrates to one", "[sampling]") {
  const FittedBrdf brdf(
      test::model_with(test::elliptical_lobe(0.25, 0.1, 0.3), {0.1, 0.1, 0.1}, {0.5, 0.5, 0.5}));
  const SpecularLobeSampler sampler(brdf);
  double integral = 0.0;
  for (const QuadratureNode& node : hemisphere_quadrature(200, 200)) {
    integral += sampler.half_vector_pdf(node.direction) * node.weight;
  }
  CHECK(integral == Approx(1.0).margin(0.01));
  const double mean_cosine = brdf.shadowing(0).mean_cosine();
  for (const Vec3& h : {Vec3{0.0, 0.0, 1.0}, direction_from_spherical(0.1, 0.3),
                        direction_from_spherical(0.15, 1.9)}) {
    const double analytic = brdf.density(0).evaluate(h) * h.z / mean_cosine;
    CHECK(sampler.half_vector_pdf(h) == Approx(analytic).epsilon(0.05));
  }
}

TEST_CASE("importance-sampled albedo agrees with the quadrature", "[sampling]") {
  const FittedBrdf brdf(
      test::model_with(test::elliptical_lobe(0.2, 0.08, 0.0), {0.0, 0.0, 0.0}, {0.9, 0.6, 0.3}));
  const SpecularLobeSampler sampler(brdf);
  const Vec3 k1 = direction_from_spherical(0.7, 1.0);
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> uniform(0.0, 1.0);
  const int n = 200000;
  Rgb estimate{0.0, 0.0, 0.0};
  int disagreements = 0;
  for (int i = 0; i < n; ++i) {
    const auto s = sampler.sample(k1, uniform(rng), uniform(rng), uniform(rng));
    if (!s) continue;
    // sample() reads pdf_h from the drawn cell; pdf() finds the cell from k2 again. Only a
    // half vector rounding onto a cell edge may land in the neighbour.
    if (std::abs(s->pdf - sampler.pdf(k1, s->k2)) > 1e-9 * s->pdf) ++disagreements;
    const Rgb f = brdf.specular(k1, s->k2);
    for (int c = 0; c < 3; ++c) estimate[c] += f[c] * s->k2.z / s->pdf / n;
  }
  CHECK(disagreements < n / 1000);
  const Rgb reference = specular_albedo(brdf, k1);
  for (int c = 0; c < 3; ++c) CHECK(estimate[c] == Approx(reference[c]).epsilon(0.01));
}
