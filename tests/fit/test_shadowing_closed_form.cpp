// The closed-form shadowing of the Student-t profile (model/shadowing_table.h) and the
// incomplete beta function it rests on (math/incomplete_beta.h): identities of I_x(a, b); g
// equal to Smith's GGX masking for beta = nu = 1 and to an independent integration of the
// 1-D marginal for other tails; the whole GGX BRDF reproduced through the evaluation path.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <random>

#include "math/errors.h"
#include "math/incomplete_beta.h"
#include "math/quadrature.h"
#include "model/fitted_brdf.h"
#include "model/shadowing_table.h"
#include "synth/analytic_brdfs.h"

using namespace brdfmap;

namespace {

DensityParameters student_t(double alpha_x, double alpha_y, double phi0, double beta, double nu,
                            double rho_s = 1.0) {
  DensityParameters p;
  p.form = DensityForm::elliptical;
  p.profile = ProfileShape::student_t;
  p.u.weights = {1.0};
  p.v.weights = {1.0};
  p.alpha_x = alpha_x;
  p.alpha_y = alpha_y;
  p.phi0 = phi0;
  p.profile_beta = beta;
  p.profile_nu = nu;
  p.rho_s = rho_s;
  return p;
}

/// g(k) from the definition's 1-D form, integrated numerically (no incomplete beta, no
/// table): g = <h.n> cos theta + A T(c), T(c) = integral over z > c of (z - c) m(z) dz with
/// the marginal m(z) = (rho_s / pi) B(1/2, nu + 1/2) a^-1/2 (1 + a z^2)^-(nu + 1/2), a = beta / nu.
/// Composite Simpson over z = c + e^y, y in [-50, 300] (the heaviest tail tested, nu = 0.6,
/// decays like e^(-0.2 y) there).
double reference_g(const DensityParameters& p, const Vec3& k) {
  const double a = p.profile_beta / p.profile_nu, nu = p.profile_nu;
  const double kx = k.x * std::cos(p.phi0) + k.y * std::sin(p.phi0);
  const double ky = -k.x * std::sin(p.phi0) + k.y * std::cos(p.phi0);
  const double along = std::hypot(p.alpha_x * kx, p.alpha_y * ky);
  const double mass = p.rho_s / p.profile_beta;
  if (along == 0.0) return mass * k.z;
  const double c = k.z / along;
  const double scale = p.rho_s / kPi * std::exp(log_beta(0.5, nu + 0.5)) / std::sqrt(a);
  const int n = 400000;  // even
  const double lo = -50.0, hi = 300.0, step = (hi - lo) / n;
  double sum = 0.0;
  for (int i = 0; i <= n; ++i) {
    const double t = std::exp(lo + i * step);  // z - c
    const double z = c + t;
    const double f = t * t * scale * std::exp(-(nu + 0.5) * std::log1p(a * z * z));
    sum += f * (i == 0 || i == n ? 1.0 : (i % 2 ? 4.0 : 2.0));
  }
  return mass * k.z + along * sum * step / 3.0;
}

}  // namespace

TEST_CASE("incomplete beta: closed-form cases, symmetry and the complete function", "[math]") {
  for (double x : {0.0, 1e-6, 0.01, 0.3, 0.5, 0.77, 0.999, 1.0}) {
    INFO("x = " << x);
    for (double a : {0.5, 1.0, 2.5, 40.0}) {
      // I_x(a, 1) = x^a and I_x(1, b) = 1 - (1 - x)^b.
      CHECK(regularized_incomplete_beta(a, 1.0, x) == Approx(std::pow(x, a)).margin(1e-14));
      CHECK(regularized_incomplete_beta(1.0, a, x) == Approx(1.0 - std::pow(1.0 - x, a)).margin(1e-14));
      for (double b : {0.5, 3.0, 700.0}) {
        CHECK(regularized_incomplete_beta(a, b, x) + regularized_incomplete_beta(b, a, 1.0 - x) ==
              Approx(1.0).margin(1e-13));
      }
    }
    // I_x(1/2, 1/2) = (2 / pi) asin(sqrt x).
    CHECK(regularized_incomplete_beta(0.5, 0.5, x) == Approx(2.0 / kPi * std::asin(std::sqrt(x))).margin(1e-14));
  }
  // I_x(a, b) for integers a, b: 1 - binomial CDF, sum_{j >= a} C(n, j) x^j (1 - x)^(n - j), n = a + b - 1.
  const int a = 3, b = 5, n = a + b - 1;
  const double x = 0.37;
  double binomial = 0.0;
  for (int j = a; j <= n; ++j) {
    binomial += std::exp(std::lgamma(n + 1.0) - std::lgamma(j + 1.0) - std::lgamma(n - j + 1.0)) *
                std::pow(x, j) * std::pow(1.0 - x, n - j);
  }
  CHECK(regularized_incomplete_beta(a, b, x) == Approx(binomial).epsilon(1e-13));
  CHECK(std::exp(log_beta(0.5, 0.5)) == Approx(kPi).epsilon(1e-14));
  CHECK_THROWS_AS(regularized_incomplete_beta(0.0, 1.0, 0.5), InvalidArgument);
  CHECK_THROWS_AS(regularized_incomplete_beta(1.0, 1.0, NAN), InvalidArgument);
}

TEST_CASE("closed-form shadowing: beta = nu = 1 is Smith's GGX masking to rounding", "[model][shadowing]") {
  for (const auto& [ax, ay, phi0] : {std::tuple{0.12, 0.12, 0.0}, std::tuple{0.35, 0.05, 0.4},
                                     std::tuple{0.8, 0.3, 2.0}}) {
    const DensityParameters p = student_t(ax, ay, phi0, 1.0, 1.0, 1.7);
    const ShadowingTable table{MicrofacetDensity(p)};
    REQUIRE(table.closed_form());
    CHECK(table.mean_cosine() == Approx(1.7).epsilon(1e-15));
    double worst = 0.0;
    for (int i = 0; i <= 60; ++i) {
      for (int j = 0; j < 24; ++j) {
        // theta up to 89.99 degrees: the horizon is where the table used to fail.
        const Vec3 k = direction_from_spherical(degrees_to_radians(89.99) * i / 60.0, kTwoPi * j / 24.0 + 0.05);
        const double kx = k.x * std::cos(phi0) + k.y * std::sin(phi0);
        const double ky = -k.x * std::sin(phi0) + k.y * std::cos(phi0);
        const double tan2 = (ax * ax * kx * kx + ay * ay * ky * ky) / (k.z * k.z);
        const double smith = 1.7 * k.z * (1.0 + 0.5 * (std::sqrt(1.0 + tan2) - 1.0));
        worst = std::max(worst, std::abs(table.g(k) - smith) / smith);
        // g_at agrees with g; g ignores the length of k.
        CHECK(table.g_at(degrees_to_radians(89.99) * i / 60.0, kTwoPi * j / 24.0 + 0.05) ==
              Approx(table.g(k)).epsilon(1e-13));
        CHECK(table.g(k * 3.0) == Approx(table.g(k)).epsilon(1e-14));
      }
    }
    CHECK(worst < 1e-11);
  }
}

TEST_CASE("closed-form shadowing: other tails match an independent integration of the marginal",
          "[model][shadowing]") {
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  for (const auto& [beta, nu] : {std::pair{1.0, 0.6}, std::pair{2.0, 2.5}, std::pair{0.7, 40.0},
                                 std::pair{1.8, 1000.0}}) {
    INFO("beta " << beta << " nu " << nu);
    const DensityParameters p = student_t(0.4, 0.15, 0.7, beta, nu, 0.9);
    const ShadowingTable table{MicrofacetDensity(p)};
    REQUIRE(table.closed_form());
    CHECK(table.mean_cosine() == Approx(0.9 / beta).epsilon(1e-15));
    double worst = 0.0;
    for (int n = 0; n < 60; ++n) {
      const Vec3 k = direction_from_spherical(kHalfPi * std::sqrt(unit(rng)) * 0.9999, kTwoPi * unit(rng));
      const double reference = reference_g(p, k);
      worst = std::max(worst, std::abs(table.g(k) - reference) / reference);
    }
    CHECK(worst < 1e-9);
  }
}

TEST_CASE("closed-form shadowing: agrees with the hemisphere quadrature of p", "[model][shadowing]") {
  // The independent check of the derivation: g as the integral of (h.k) p(h) over the
  // hemisphere, with a fine quadrature (its own error ~1e-5 near the horizon).
  const std::vector<QuadratureNode> nodes = hemisphere_quadrature(768, 384);
  for (const auto& [beta, nu] : {std::pair{1.0, 1.0}, std::pair{1.5, 4.0}}) {
    const DensityParameters p = student_t(0.3, 0.1, 0.3, beta, nu);
    const MicrofacetDensity density(p);
    const ShadowingTable table(density);
    for (double theta_deg : {0.0, 30.0, 60.0, 80.0, 88.0}) {
      for (double phi : {0.2, 1.3, 2.9}) {
        const Vec3 k = direction_from_spherical(degrees_to_radians(theta_deg), phi);
        CHECK(table.g(k) == Approx(ShadowingTable::direct_g(density, nodes, k)).epsilon(1e-4));
      }
    }
  }
}

TEST_CASE("closed-form shadowing: isotropic lobes are exactly rotation invariant", "[model][shadowing]") {
  const ShadowingTable table{MicrofacetDensity(student_t(0.2, 0.2, 1.1, 1.3, 2.0))};
  for (double theta : {0.3, 1.2, 1.55}) {
    const double first = table.g_at(theta, 0.0);
    for (int j = 1; j < 24; ++j) CHECK(std::abs(table.g_at(theta, kTwoPi * j / 24.0) - first) <= 1e-15 * first);
  }
}

TEST_CASE("closed-form shadowing: a GGX truth is reproduced through FittedBrdf", "[model][shadowing]") {
  GgxParameters g;
  g.alpha_x = 0.3;
  g.alpha_y = 0.08;
  g.tangent_angle = 0.5;
  g.r0 = {0.9, 0.6, 0.5};
  g.rho_d = {0.05, 0.04, 0.03};
  const AnisotropicGgx truth(g);
  FitParameters parameters;
  parameters.rho_d = g.rho_d;
  parameters.set_schlick(g.r0);
  parameters.lobes = {student_t(g.alpha_x, g.alpha_y, g.tangent_angle, 1.0, 1.0)};
  const FittedBrdf model(parameters);
  const MicrofacetDensity& density = model.density(0);
  const ShadowingTable& table = model.shadowing(0);
  std::mt19937 rng(9);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  double worst_exact = 0.0, worst_fast = 0.0;
  for (int n = 0; n < 3000; ++n) {
    const Vec3 k1 = direction_from_spherical(degrees_to_radians(89.5) * unit(rng), kTwoPi * unit(rng));
    const Vec3 k2 = direction_from_spherical(degrees_to_radians(89.5) * unit(rng), kTwoPi * unit(rng));
    const Rgb t = *truth.evaluate(k1, k2);
    // The model's formula with p evaluated exactly and g from the closed form: rounding only.
    const Vec3 h = half_vector(k1, k2);
    const double lobe = density.evaluate(h) * table.mean_cosine() / (4.0 * table.g(k1) * table.g(k2));
    const Rgb f = *model.evaluate(k1, k2);  // the fast path: p from its 4096-node table
    for (int c = 0; c < 3; ++c) {
      const double exact = parameters.rho_d[c] / kPi + lobe * parameters.amplitude(c, k1.dot(h));
      worst_exact = std::max(worst_exact, std::abs(exact - t[c]) / t[c]);
      worst_fast = std::max(worst_fast, std::abs(f[c] - t[c]) / t[c]);
    }
  }
  CHECK(worst_exact < 1e-9);
  // The fast path's profile table is within ~1e-5 of the lobe's peak (microfacet_density.h).
  CHECK(worst_fast < 1e-4);
}
