// The elliptical density form (model/microfacet_density.h), its axes (fit/lobe_axes.h), the
// free specular amplitude (fit/fresnel_fit.h) and the isotropy of a fit: properties that each
// fail when the formula, the Jacobian, the fit or the symmetry is wrong.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <functional>
#include <cstdint>
#include <random>

#include "fit/em_fitter.h"
#include "fit/fitter.h"
#include "fit/fresnel_fit.h"
#include "fit/lobe_axes.h"
#include "fit/observed_distribution.h"
#include "table/table_isotropy.h"
#include "math/quadrature.h"
#include "model/fitted_brdf.h"
#include "model/microfacet_density.h"
#include "synth/analytic_brdfs.h"
#include "synth/sample_table.h"

using namespace brdfmap;

namespace {

Vec3 random_half_vector(std::mt19937_64& rng) {
  std::uniform_real_distribution<double> uniform(0.0, 1.0);
  const double theta = 0.5 * kHalfPi * uniform(rng) * 1.7;  // up to ~76 degrees
  return direction_from_spherical(theta, kTwoPi * uniform(rng));
}

/// `count` random half vectors (random_half_vector from a generator seeded with `seed`) and the
/// truth's density at each: the density estimates the lobe-axis search takes.
struct SampledLobe {
  std::vector<Vec3> h;
  std::vector<double> p;
};
SampledLobe sampled_lobe(const AnisotropicGgx& truth, std::uint64_t seed, int count) {
  std::mt19937_64 rng(seed);
  SampledLobe out;
  for (int i = 0; i < count; ++i) {
    out.h.push_back(random_half_vector(rng));
    out.p.push_back(truth.distribution(out.h.back()));
  }
  return out;
}

GgxParameters ggx(double ax, double ay, double tangent_deg) {
  GgxParameters p;
  p.alpha_x = ax;
  p.alpha_y = ay;
  p.tangent_angle = degrees_to_radians(tangent_deg);
  p.r0 = {0.04, 0.04, 0.04};
  p.rho_d = {0.0, 0.0, 0.0};
  return p;
}

/// The elliptical density fitted by the EM to the exact profile of `truth` on the fitter's grid
/// (standard preset: 72 theta bins -> 144 zeta cells per half, M = 16).
/// An elliptical lobe D(h) with its axes, to fit exactly.
struct ExactLobe {
  GgxParameters g;                         ///< axes (alpha_x, alpha_y, tangent_angle)
  std::function<double(const Vec3&)> D;    ///< the density, any scale
};

/// Beckmann with the axes of `g`: D = exp(-s) / (pi a_x a_y cos^4 theta_h), s the elliptical
/// slope radius squared (the Gaussian-slope lobe of the Ward models).
ExactLobe beckmann(const GgxParameters& g) {
  return {g, [g](const Vec3& h) {
            if (h.z <= 0.0) return 0.0;
            const double s = elliptical_radius_squared(h, g.tangent_angle, g.alpha_x, g.alpha_y);
            return std::exp(-s) / (kPi * g.alpha_x * g.alpha_y * h.z * h.z * h.z * h.z);
          }};
}

DensityParameters fit_exact_profile(const ExactLobe& lobe) {
  const GgxParameters& g = lobe.g;
  const DistributionGrid grid = make_elliptical_grid(144, g.tangent_angle, g.alpha_x, g.alpha_y);
  // Cell centres carry the exact profile (at the half vector along the x axis with that s).
  std::vector<int> cells;
  std::vector<double> values;
  for (int i = 0; i < 2000; ++i) {
    const double zeta = (i + 0.5) / 2000.0 * 0.999;
    const double root = 1.0 - zeta * zeta;  // (1 + s)^(-1/2)
    const double s = 1.0 / (root * root) - 1.0;
    const double slope = g.alpha_x * std::sqrt(s);
    const double c = std::cos(g.tangent_angle), sn = std::sin(g.tangent_angle);
    const Vec3 h = Vec3{slope * c, slope * sn, 1.0}.normalized();
    if (h.z < std::cos(degrees_to_radians(85.0))) continue;
    cells.push_back(grid.locate(h));
    values.push_back(lobe.D(h) * grid.value_factor(h));
  }
  const ObservedDistribution d = bin_distribution(grid, cells, values);
  EmSettings settings;
  settings.max_iterations = 480;
  settings.tolerance = 1e-9;
  settings.impute_missing = true;
  settings.min_a_spacing = 0.5 * grid.a_step;
  settings.min_b_spacing = grid.b_period;
  EmState state = best_initial_em_state(d, 16, 1, settings);
  state.u.spacing = std::max(state.u.spacing, settings.min_a_spacing);
  state.v.spacing = grid.b_period;
  const EmReport report = run_em(d, state, settings);
  REQUIRE_FALSE(report.failed);
  DensityParameters p;
  p.form = DensityForm::elliptical;
  p.rho_s = state.rho_s;
  p.u = {state.u.weights, state.u.offset, state.u.spacing, state.u.period};
  p.v = {state.v.weights, state.v.offset, state.v.spacing, state.v.period};
  p.phi0 = g.tangent_angle;
  p.alpha_x = g.alpha_x;
  p.alpha_y = g.alpha_y;
  return p;
}

/// Relative L2 distance of p (h.n) over the hemisphere, both normalised to <h.n> = 1 (p is only
/// defined up to scale).
double relative_l2(const MicrofacetDensity& density, const std::function<double(const Vec3&)>& D) {
  const std::vector<QuadratureNode> nodes = hemisphere_quadrature(256, 128);
  double mean_fit = 0.0, mean_true = 0.0;
  for (const QuadratureNode& n : nodes) {
    mean_fit += density.evaluate(n.direction) * n.direction.z * n.weight;
    mean_true += D(n.direction) * n.direction.z * n.weight;
  }
  double error = 0.0, norm = 0.0;
  for (const QuadratureNode& n : nodes) {
    const double a = density.evaluate(n.direction) / mean_fit;
    const double b = D(n.direction) / mean_true;
    error += (a - b) * (a - b) * n.direction.z * n.weight;
    norm += b * b * n.direction.z * n.weight;
  }
  return std::sqrt(error / norm);
}

}  // namespace

TEST_CASE("elliptical: GGX is exactly the profile 1 - zeta^2", "[model][elliptical]") {
  std::mt19937_64 rng(7);
  for (const GgxParameters& g : {ggx(0.12, 0.12, 0.0), ggx(0.35, 0.05, 20.0), ggx(0.5, 0.3, -65.0)}) {
    const AnisotropicGgx truth(g);
    for (int i = 0; i < 500; ++i) {
      const Vec3 h = random_half_vector(rng);
      const SlopeCoordinates xy = slope_coordinates(h, g.tangent_angle);
      const double x = xy.x / g.alpha_x, y = xy.y / g.alpha_y;
      const double s = x * x + y * y;
      CHECK(elliptical_radius_squared(h, g.tangent_angle, g.alpha_x, g.alpha_y) ==
            Approx(s).epsilon(1e-12));
      const double zeta = elliptical_coordinate(s);
      const double cos2 = h.z * h.z;
      const double p = (1.0 - zeta * zeta) /
                       (kPi * g.alpha_x * g.alpha_y * elliptical_profile_factor(s) * cos2 * cos2);
      CHECK(p == Approx(truth.distribution(h)).epsilon(1e-10));
    }
  }
}

TEST_CASE("elliptical: the density fitted to an exact GGX profile reproduces D and the BRDF",
          "[model][elliptical]") {
  // Tolerances measured on these lobes and stated here: relative L2 of p (h.n) over the
  // hemisphere below 3 %, the BRDF through FittedBrdf (table mode) below 4 % relative RMS.
  for (const GgxParameters& g : {ggx(0.12, 0.12, 0.0), ggx(0.35, 0.05, 0.0), ggx(0.5, 0.35, 30.0)}) {
    const AnisotropicGgx truth(g);
    const DensityParameters fitted =
        fit_exact_profile({g, [&truth](const Vec3& h) { return truth.distribution(h); }});
    const double error = relative_l2(MicrofacetDensity(fitted),
                                     [&truth](const Vec3& h) { return truth.distribution(h); });
    INFO("alpha " << g.alpha_x << " x " << g.alpha_y << ": relative L2 " << error);
    CHECK(error < 0.03);

    FitParameters parameters;
    parameters.rho_d = {0.0, 0.0, 0.0};
    parameters.set_schlick(g.r0);
    parameters.lobes = {fitted};
    const FittedBrdf model(parameters);
    double brdf_error = 0.0, brdf_norm = 0.0;
    for (double theta_i = 5.0; theta_i < 80.0; theta_i += 10.0) {
      for (double theta_o = 5.0; theta_o < 80.0; theta_o += 10.0) {
        for (double phi_o = 0.0; phi_o < 360.0; phi_o += 15.0) {
          const Vec3 k1 = direction_from_spherical(degrees_to_radians(theta_i), 0.3);
          const Vec3 k2 = direction_from_spherical(degrees_to_radians(theta_o), degrees_to_radians(phi_o));
          const double f = (*model.evaluate(k1, k2))[0];
          const double t = (*truth.evaluate(k1, k2))[0];
          brdf_error += (f - t) * (f - t) * k1.z * k1.z;
          brdf_norm += t * t * k1.z * k1.z;
        }
      }
    }
    INFO("BRDF relative RMS " << std::sqrt(brdf_error / brdf_norm));
    CHECK(std::sqrt(brdf_error / brdf_norm) < 0.04);
  }
}

TEST_CASE("elliptical: the density fitted to an exact Gaussian-slope (Ward-like) profile reproduces it",
          "[model][elliptical]") {
  // The Ward lobes of the benchmark suite have Gaussian slopes: exp(-s), a profile that vanishes
  // well before |zeta| = 1. Tolerance stated from the measured 3.0-3.5 %: relative L2 of
  // p (h.n) below 5 % (a constrained mixture of one width follows the GGX cap more closely).
  for (const GgxParameters& g : {ggx(0.30, 0.12, 30.0), ggx(0.5, 0.35, 0.0), ggx(0.1, 0.1, 0.0)}) {
    const ExactLobe lobe = beckmann(g);
    const double error = relative_l2(MicrofacetDensity(fit_exact_profile(lobe)), lobe.D);
    INFO("alpha " << g.alpha_x << " x " << g.alpha_y << ": relative L2 " << error);
    CHECK(error < 0.05);
  }
}

TEST_CASE("elliptical: the shadowing of an isotropic density is exactly rotation invariant",
          "[model][elliptical]") {
  const AnisotropicGgx round(ggx(0.2, 0.2, 0.0));
  const DensityParameters p =
      fit_exact_profile({round.parameters(), [&round](const Vec3& h) { return round.distribution(h); }});
  FitParameters parameters;
  parameters.set_schlick({0.04, 0.04, 0.04});
  parameters.rho_d = {0.1, 0.1, 0.1};
  parameters.lobes = {p};
  const FittedBrdf model(parameters);
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> uniform(0.0, 1.0);
  for (int i = 0; i < 200; ++i) {
    const double ti = kHalfPi * 0.95 * uniform(rng), to = kHalfPi * 0.95 * uniform(rng);
    const double dphi = kTwoPi * uniform(rng);
    double lo = INFINITY, hi = 0.0;
    for (int r = 0; r < 12; ++r) {
      const double rot = kTwoPi * r / 12.0 + 0.123;
      const double f = (*model.evaluate(direction_from_spherical(ti, rot),
                                        direction_from_spherical(to, rot + dphi)))[0];
      lo = std::min(lo, f);
      hi = std::max(hi, f);
    }
    CHECK((hi - lo) / hi < 1e-6);
  }
}

TEST_CASE("elliptical: a fit of an isotropic table is isotropic and rotation invariant",
          "[fit][elliptical]") {
  GgxParameters g = ggx(0.15, 0.15, 0.0);
  g.rho_d = {0.3, 0.2, 0.1};
  const AnisotropicGgx truth(g);
  const BrdfTable table = sample_table(truth, SynthGrid::utia());
  const FitResult r = fit_brdf(table, FitOptions{});
  REQUIRE(r.diagnostics.status != FitStatus::failed);
  INFO(r.diagnostics.isotropy_reason);
  CHECK(r.diagnostics.isotropic);
  const FittedBrdf model(r.parameters);
  double worst = 0.0;
  for (double ti : {10.0, 40.0, 70.0}) {
    for (double to : {5.0, 35.0, 60.0, 85.0}) {
      for (double dphi : {0.0, 90.0, 170.0}) {
        double lo = INFINITY, hi = 0.0;
        for (int rot = 0; rot < 24; ++rot) {
          const double a = degrees_to_radians(15.0 * rot + 3.0);
          const double f = (*model.evaluate(direction_from_spherical(degrees_to_radians(ti), a),
                                            direction_from_spherical(degrees_to_radians(to), a + degrees_to_radians(dphi))))[1];
          lo = std::min(lo, f);
          hi = std::max(hi, f);
        }
        worst = std::max(worst, (hi - lo) / hi);
      }
    }
  }
  CHECK(worst < 0.01);
}

TEST_CASE("elliptical: the lobe axes of an anisotropic GGX are recovered", "[fit][elliptical]") {
  for (double tangent : {0.0, 25.0, 120.0}) {
    const SampledLobe lobe = sampled_lobe(AnisotropicGgx(ggx(0.30, 0.08, tangent)), 3, 20000);
    const LobeAxes axes = estimate_lobe_axes(lobe.h, lobe.p, degrees_to_radians(tangent) + 0.2, true);
    const double ratio = axes.alpha_x / axes.alpha_y;
    // The ellipse has a 180-degree symmetry and swapping the axes is a 90-degree turn.
    const double turn = ratio >= 1.0 ? 0.0 : kHalfPi;
    const double angle_error =
        std::fabs(std::remainder(axes.phi0 + turn - degrees_to_radians(tangent), kPi));
    INFO("tangent " << tangent << ": phi0 " << radians_to_degrees(axes.phi0) << " ratio " << ratio);
    CHECK(std::max(ratio, 1.0 / ratio) == Approx(0.30 / 0.08).epsilon(0.05));
    CHECK(radians_to_degrees(angle_error) < 2.0);
    CHECK(axes.unexplained_anisotropic < 0.1 * axes.unexplained_isotropic);
    // The scale: GGX falls to half its peak at s = sqrt(2) - 1, which the scale is set to.
    CHECK(std::sqrt(axes.alpha_x * axes.alpha_y) == Approx(std::sqrt(0.30 * 0.08)).epsilon(0.1));
  }
}

TEST_CASE("elliptical: the circle of an axis search is the isotropic search's result", "[fit][elliptical]") {
  // The fit takes circle_of() of the anisotropic search when it decides for a circle: it must be
  // exactly what a search for a circle alone returns, for an anisotropic and an isotropic lobe.
  for (double ratio : {1.0, 3.0}) {
    const SampledLobe lobe = sampled_lobe(AnisotropicGgx(ggx(0.3, 0.3 / ratio, 20.0)), 7, 5000);
    const LobeAxes circle = circle_of(estimate_lobe_axes(lobe.h, lobe.p, 0.5, true));
    const LobeAxes alone = estimate_lobe_axes(lobe.h, lobe.p, 0.0, false);
    CHECK(circle.phi0 == alone.phi0);
    CHECK(circle.alpha_x == alone.alpha_x);
    CHECK(circle.alpha_y == alone.alpha_y);
    CHECK(circle.unexplained_isotropic == alone.unexplained_isotropic);
    CHECK(circle.unexplained_anisotropic == alone.unexplained_anisotropic);
    CHECK(circle.isotropic_alpha == alone.isotropic_alpha);
  }
  // Too few estimates: the defaults either way.
  const std::vector<Vec3> few(3, Vec3{0.0, 0.0, 1.0});
  const std::vector<double> ones(3, 1.0);
  CHECK(circle_of(estimate_lobe_axes(few, ones, 0.5, true)).alpha_x == estimate_lobe_axes(few, ones, 0.0, false).alpha_x);
}

TEST_CASE("amplitude: the constrained least squares is optimal and feasible", "[fit][amplitude]") {
  std::mt19937_64 rng(5);
  std::normal_distribution<double> noise(0.0, 1.0);
  std::uniform_real_distribution<double> uniform(0.0, 1.0);
  for (int trial = 0; trial < 40; ++trial) {
    AmplitudeAccumulator acc;
    const double a_true = 2.0 * uniform(rng) - 0.5, e_true = 2.0 * uniform(rng) - 0.5;
    for (int i = 0; i < 200; ++i) {
      const double k = uniform(rng), q = std::pow(uniform(rng), 3.0);
      const double f = k * (a_true * (1.0 - q) + e_true * q) + 0.05 * noise(rng);
      acc.add(f, k, q, 1.0);
    }
    for (bool bounded : {false, true}) {
      const AmplitudeFit fit = fit_amplitude(acc, bounded);
      const double a = fit.normal, e = fit.normal + fit.rise;
      CHECK(a >= 0.0);
      CHECK(e >= -1e-12);
      if (bounded) {
        CHECK(a <= 1.0 + 1e-12);
        CHECK(e <= 1.0 + 1e-12);
      }
      // No feasible point nearby is better (a convex problem: local = global).
      for (int probe = 0; probe < 50; ++probe) {
        double a2 = std::max(0.0, a + 0.05 * noise(rng)), e2 = std::max(0.0, e + 0.05 * noise(rng));
        if (bounded) {
          a2 = std::min(a2, 1.0);
          e2 = std::min(e2, 1.0);
        }
        CHECK(acc.error(a2, e2 - a2) >= fit.error - 1e-9 * std::max(1.0, fit.error));
      }
    }
  }
}

TEST_CASE("elliptical: an anisotropic lobe measured in one plane of incidence stays anisotropic",
          "[fit][elliptical]") {
  // A goniometer layout (one phi_i) of brushed metal: the table is a function of phi_o - phi_i,
  // but its half vectors cover every azimuth and show the ellipse. Fitted as a circle (what a
  // one-phi_i rule did), its held-out error went from 0.03 to 1.1.
  GgxParameters g = ggx(0.35, 0.05, 0.0);
  g.rho_d = {0.02, 0.02, 0.02};
  const AnisotropicGgx truth(g);
  BrdfTable table = sample_table(truth, SynthGrid::instrument({0, 20, 40, 60}, {180}, 1, 10, 75));
  mark_isotropy(table, false);
  REQUIRE(table.isotropic);  // the table's layout, which the interpolator uses
  const FitResult r = fit_brdf(table, FitOptions{});
  REQUIRE(r.diagnostics.status != FitStatus::failed);
  INFO(r.diagnostics.isotropy_reason);
  CHECK_FALSE(r.diagnostics.isotropic);
  const auto& lobe = r.parameters.lobes[0];
  CHECK(std::max(lobe.alpha_x, lobe.alpha_y) / std::min(lobe.alpha_x, lobe.alpha_y) > 4.0);
  // Declared isotropic (the user knows better), auto takes the circle.
  mark_isotropy(table, true);
  const FitResult declared = fit_brdf(table, FitOptions{});
  INFO(declared.diagnostics.isotropy_reason);
  CHECK(declared.diagnostics.isotropic);
}
