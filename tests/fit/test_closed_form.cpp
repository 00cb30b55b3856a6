// The closed-form (Student-t) elliptical profile: its value-space fit (fit/closed_form_fit.h),
// the joint diffuse + amplitude least squares it uses, the Nelder-Mead minimiser, and the
// `--profile auto` choice in the fitter.
#include <catch2/catch.hpp>

#include <array>
#include <cmath>
#include <random>

#include "fit/accuracy.h"
#include "fit/closed_form_binning.h"
#include "fit/closed_form_fit.h"
#include "fit/fitter.h"
#include "fit/fresnel_fit.h"
#include "fit/sample_preparation.h"
#include "math/errors.h"
#include "math/nelder_mead.h"
#include "model/fitted_brdf.h"
#include "model/microfacet_density.h"
#include "synth/analytic_brdfs.h"
#include "synth/sample_table.h"
#include "fit_test_support.h"

using namespace brdfmap;

namespace {

/// The closed form's sample of a prepared one with `value`: its half vector, weight, the
/// 1 / (4 cos theta_i cos theta_o cos^4 theta_h) of the density's estimate, and cos theta_d.
ClosedFormSample closed_form_point(const PreparedSample& s, const Rgb& value) {
  const double cos2 = s.h.z * s.h.z;
  return {s.h, s.weight, 1.0 / (4.0 * s.k1.z * s.k2.z * cos2 * cos2), s.cos_d, value};
}

}  // namespace

using test::copper;
using test::held_out_error;
using test::plastic;

TEST_CASE("closed form: Nelder-Mead finds the minimum of the Rosenbrock valley", "[math]") {
  const NelderMeadResult r = minimize_nelder_mead(
      [](const std::vector<double>& x) {
        return 100.0 * (x[1] - x[0] * x[0]) * (x[1] - x[0] * x[0]) + (1.0 - x[0]) * (1.0 - x[0]);
      },
      {-1.2, 1.0}, {0.3, 0.3}, 1e-9, 2000);
  CHECK(r.x[0] == Approx(1.0).margin(1e-4));
  CHECK(r.x[1] == Approx(1.0).margin(1e-4));
  CHECK(r.value < 1e-8);
}

TEST_CASE("closed form: the joint diffuse and amplitude least squares is optimal and feasible",
          "[fit][amplitude]") {
  std::mt19937_64 rng(17);
  std::normal_distribution<double> noise(0.0, 1.0);
  std::uniform_real_distribution<double> uniform(0.0, 1.0);
  for (int trial = 0; trial < 40; ++trial) {
    AmplitudeAccumulator acc;
    const double d_true = 0.3 * uniform(rng) - 0.05;  // sometimes below 0: the bound is active
    const double a_true = 1.5 * uniform(rng) - 0.3, e_true = 1.5 * uniform(rng) - 0.3;
    for (int i = 0; i < 300; ++i) {
      const double k = 3.0 * uniform(rng), q = std::pow(uniform(rng), 3.0);
      const double f = d_true / kPi + k * (a_true * (1.0 - q) + e_true * q) + 0.02 * noise(rng);
      acc.add(f, k, q, 0.2 + uniform(rng));
    }
    for (bool bounded : {false, true}) {
      const AmplitudeDiffuseFit fit = fit_amplitude_and_diffuse(acc, bounded, 0.5);
      const double a = fit.amplitude.normal, e = fit.amplitude.normal + fit.amplitude.rise;
      CHECK(fit.rho_d >= 0.0);
      CHECK(fit.rho_d <= 0.5 + 1e-12);
      CHECK(a >= 0.0);
      CHECK(e >= -1e-12);
      if (bounded) {
        CHECK(a <= 1.0 + 1e-12);
        CHECK(e <= 1.0 + 1e-12);
      }
      // The error it reports is the error of what it returns ...
      AmplitudeAccumulator at = acc;
      at.set_rho_d(fit.rho_d);
      CHECK(at.error(a, e - a) == Approx(fit.amplitude.error).epsilon(1e-9).margin(1e-12));
      // ... and no feasible point nearby is better (convex: local = global).
      for (int probe = 0; probe < 60; ++probe) {
        const double d2 = std::clamp(fit.rho_d + 0.05 * noise(rng), 0.0, 0.5);
        double a2 = std::max(0.0, a + 0.05 * noise(rng)), e2 = std::max(0.0, e + 0.05 * noise(rng));
        if (bounded) {
          a2 = std::min(a2, 1.0);
          e2 = std::min(e2, 1.0);
        }
        AmplitudeAccumulator other = acc;
        other.set_rho_d(d2);
        CHECK(other.error(a2, e2 - a2) >= fit.amplitude.error - 1e-9 * std::max(1.0, fit.amplitude.error));
      }
    }
  }
}

TEST_CASE("closed form: the shared rise recovers a tied amplitude and is optimal over r",
          "[fit][amplitude]") {
  std::mt19937_64 rng(23);
  std::normal_distribution<double> noise(0.0, 1.0);
  std::uniform_real_distribution<double> uniform(0.0, 1.0);
  for (double r_true : {1.0, 0.0, -0.03, 0.6}) {  // -0.03: F(grazing) of channel b still >= 0
    const Rgb a_true{0.9, 0.6, 0.04}, d_true{0.02, 0.1, 0.3};
    std::array<AmplitudeAccumulator, 3> acc;
    for (int i = 0; i < 2000; ++i) {
      const double k = 2.0 * uniform(rng), q = std::pow(uniform(rng), 4.0), w = 0.5 + uniform(rng);
      for (int c = 0; c < 3; ++c) {
        const double b = r_true * (1.0 - a_true[c]);
        acc[c].add(d_true[c] / kPi + k * (a_true[c] + b * q) + 1e-4 * noise(rng), k, q, w);
      }
    }
    const SharedRiseFit fit = fit_shared_rise(acc, {0, 1, 2}, false, {1.0, 1.0, 1.0});
    REQUIRE(fit.valid);
    INFO("r true " << r_true << ", fitted " << fit.ratio);
    CHECK(fit.ratio == Approx(r_true).margin(0.01));
    double sum = 0.0;
    for (int c = 0; c < 3; ++c) {
      const AmplitudeDiffuseFit& ch = fit.channels[c];
      CHECK(ch.amplitude.normal == Approx(a_true[c]).margin(2e-3));
      CHECK(ch.rho_d == Approx(d_true[c]).margin(2e-3));
      // The rise really is tied, and F >= 0 at grazing.
      CHECK(ch.amplitude.rise == Approx(fit.ratio * (1.0 - ch.amplitude.normal)).margin(1e-9));
      CHECK(ch.amplitude.normal + ch.amplitude.rise >= -1e-12);
      sum += ch.amplitude.error;
    }
    CHECK(fit.error == Approx(sum).epsilon(1e-12));
    // At least as good as the truth's own numbers, and the free per-channel fit (two numbers
    // more) at least as good as it.
    double truth_error = 0.0;
    for (int c = 0; c < 3; ++c) {
      AmplitudeAccumulator at = acc[c];
      at.set_rho_d(d_true[c]);
      truth_error += at.error(a_true[c], r_true * (1.0 - a_true[c]));
    }
    CHECK(fit.error <= truth_error * (1.0 + 1e-9));
    // r fixed at the optimum found costs nothing; Schlick's r = 1 is as good only when the
    // data have it.
    CHECK(fit_shared_rise_at(acc, {0, 1, 2}, false, {1.0, 1.0, 1.0}, fit.ratio).error ==
          Approx(fit.error).epsilon(1e-12));
    const double schlick_error = fit_shared_rise_at(acc, {0, 1, 2}, false, {1.0, 1.0, 1.0}, 1.0).error;
    if (r_true == 1.0) {
      CHECK(schlick_error <= fit.error * 1.02);  // within the fitter's tolerance (fitter.cpp)
    } else {
      CHECK(schlick_error > 2.0 * fit.error);
    }
    double free_error = 0.0;
    for (int c = 0; c < 3; ++c) free_error += fit_amplitude_and_diffuse(acc[c], false, 1.0).amplitude.error;
    CHECK(free_error <= fit.error * (1.0 + 1e-9));
  }
}

TEST_CASE("closed form: GGX is the profile beta = nu = 1 on its own axes", "[model][elliptical]") {
  const GgxParameters g = copper(0.3, 0.1, 20.0);
  const AnisotropicGgx truth(g);
  DensityParameters p;
  p.form = DensityForm::elliptical;
  p.u.weights = {1.0};
  p.v.weights = {1.0};
  p.phi0 = g.tangent_angle;
  p.alpha_x = g.alpha_x;
  p.alpha_y = g.alpha_y;
  p.profile = ProfileShape::student_t;
  const MicrofacetDensity density(p);
  std::mt19937_64 rng(2);
  std::uniform_real_distribution<double> uniform(0.0, 1.0);
  for (int i = 0; i < 200; ++i) {
    const Vec3 h = direction_from_spherical(1.4 * uniform(rng), kTwoPi * uniform(rng));
    // Same scale: p = D exactly (rho_s 1 and the GGX normalisation 1 / (pi a_x a_y)).
    CHECK(density.evaluate(h) == Approx(truth.distribution(h)).epsilon(1e-12));
    // nu = 1: the fast path is the elementary formula too (no profile table).
    CHECK(density.evaluate_fast(h) == Approx(truth.distribution(h)).epsilon(1e-13));
  }
  // The profile u(zeta) = 1 - zeta^2 (microfacet_density.h).
  for (double zeta : {0.0, 0.3, 0.7, 0.95}) CHECK(density.profile(zeta) == Approx(1.0 - zeta * zeta).epsilon(1e-12));
}

TEST_CASE("closed form: an anisotropic GGX metal is recovered, in the hole too", "[fit][elliptical]") {
  const GgxParameters g = copper(0.35, 0.05, 0.0);
  const AnisotropicGgx truth(g);
  const BrdfTable table = test::utia_without_grazing(truth);
  FitOptions options;
  options.profile = ProfileMode::student_t;
  const FitResult r = fit_brdf(table, options);
  REQUIRE(r.diagnostics.status != FitStatus::failed);
  const DensityParameters& lobe = r.parameters.lobes.at(0);
  REQUIRE(lobe.profile == ProfileShape::student_t);
  INFO(r.diagnostics.profile_reason);
  // GGX: nu = 1, and the axes / sqrt(beta) are the truth's (the axis ratio refined: 7.0).
  CHECK(lobe.profile_nu == Approx(1.0).epsilon(0.01));
  const double ax = lobe.alpha_x / std::sqrt(lobe.profile_beta), ay = lobe.alpha_y / std::sqrt(lobe.profile_beta);
  CHECK(std::max(ax, ay) == Approx(0.35).epsilon(0.01));
  CHECK(std::min(ax, ay) == Approx(0.05).epsilon(0.01));
  for (int c = 0; c < 3; ++c) {
    // A metal's floor is ~1/1000 of its peak, and on UTIA's 15-degree steps it trades with
    // the lobe's far tail: within 5e-4 absolute (2.5 %); the BRDF's errors are checked below.
    CHECK(r.parameters.rho_d[c] == Approx(0.02).margin(5e-4));
    CHECK(r.parameters.fresnel_r0[c] == Approx(g.r0[c]).epsilon(0.01));
  }
  const FittedBrdf model(r.parameters);
  const AccuracyReport acc =
      measure_accuracy(model, truth, evaluation_directions(), degrees_to_radians(75.0));
  CHECK(acc.observed.rel_rms_cos < 0.001);
  CHECK(acc.missing.rel_rms_cos < 0.002);
}

TEST_CASE("closed form: the axes' angle of a turned anisotropic lobe is refined", "[fit][elliptical]") {
  // The axis estimate alone is ~0.03 degrees off for a 7:1 lobe, which moves s by ~1 % at the
  // lobe's flank; refined with the closed form it is within 0.01 degrees.
  for (double tangent_deg : {20.0, -37.0}) {
    INFO("tangent " << tangent_deg << " degrees");
    const AnisotropicGgx truth(copper(0.35, 0.05, tangent_deg));
    FitOptions options;
    options.profile = ProfileMode::student_t;
    const FitResult r = fit_brdf(test::utia_without_grazing(truth), options);
    REQUIRE(r.diagnostics.status != FitStatus::failed);
    const double found = radians_to_degrees(wrap_angle(r.parameters.lobes.at(0).phi0, kPi));
    const double expected = radians_to_degrees(wrap_angle(degrees_to_radians(tangent_deg), kPi));
    CHECK(std::abs(found - expected) < 0.01);
  }
}

TEST_CASE("closed form: on a goniometer layout a GGX plastic predicts a held-out incidence",
          "[fit][elliptical]") {
  // A Mini-Diff-like layout: theta_i 0, 20, 40, 60 at one phi_i; 60 is held out.
  const AnisotropicGgx truth(plastic());
  std::vector<BrdfSample> held;
  const BrdfTable table = test::goniometer_holding_60(truth, held);
  REQUIRE(!held.empty());
  FitOptions closed;
  closed.profile = ProfileMode::student_t;
  FitOptions mixture;
  mixture.profile = ProfileMode::mixture;
  const FitResult rc = fit_brdf(table, closed), rm = fit_brdf(table, mixture);
  REQUIRE(rc.diagnostics.status != FitStatus::failed);
  REQUIRE(rm.diagnostics.status != FitStatus::failed);
  const double error_closed = held_out_error(FittedBrdf(rc.parameters), held);
  const double error_mixture = held_out_error(FittedBrdf(rm.parameters), held);
  INFO("held-out relative RMS: closed form " << error_closed << ", mixture " << error_mixture);
  // The separation's rho_d is biased by the tail; fitted jointly it is the truth's.
  CHECK(rc.parameters.rho_d[0] == Approx(0.45).epsilon(1e-3));
  CHECK(error_closed < 0.003);
  CHECK(error_closed < 0.5 * error_mixture);
}

TEST_CASE("closed form: an isotropic fit stays exactly isotropic", "[fit][elliptical]") {
  const AnisotropicGgx truth(plastic());
  const BrdfTable table = sample_table(truth, SynthGrid::utia());
  const FitResult r = fit_brdf(table, FitOptions{});
  REQUIRE(r.diagnostics.status != FitStatus::failed);
  REQUIRE(r.diagnostics.isotropic);
  const DensityParameters& lobe = r.parameters.lobes.at(0);
  CHECK(lobe.profile == ProfileShape::student_t);
  // The ratio refinement is off for an isotropic fit: the axes are equal to the last bit.
  CHECK(lobe.alpha_x == lobe.alpha_y);
  CHECK(MicrofacetDensity(lobe).isotropic());
}

TEST_CASE("closed form: profile auto keeps the mixture for a lobe no Student-t can follow",
          "[fit][elliptical]") {
  // A ring of facets tilted ~25 degrees from the normal (a profile peaking at zeta = 0.47, not
  // at 0): a mixture of the fitter's own family represents it, no Student-t lobe does.
  FitParameters ring;
  ring.rho_d = {0.2, 0.2, 0.2};
  ring.set_schlick({0.05, 0.05, 0.05});
  DensityParameters lobe;
  lobe.form = DensityForm::elliptical;
  lobe.alpha_x = lobe.alpha_y = 0.3;
  lobe.u.offset = -1.0;
  lobe.u.spacing = 2.0 / 17.0;  // means -1 + k 2/17, k = 1..16
  lobe.u.weights.assign(16, 0.0);
  for (int k : {4, 5, 12, 13}) lobe.u.weights[k - 1] = 0.25;  // around zeta = -+0.47
  lobe.v.weights = {1.0};
  lobe.v.spacing = kTwoPi;
  ring.lobes = {lobe};
  const FittedBrdf truth(ring);
  const BrdfTable table = sample_table(truth, SynthGrid::utia());
  const FitResult r = fit_brdf(table, FitOptions{});
  REQUIRE(r.diagnostics.status != FitStatus::failed);
  INFO(r.diagnostics.profile_reason);
  CHECK(r.diagnostics.profile_reason.rfind("mixture:", 0) == 0);
  CHECK(r.parameters.lobes.at(0).profile == ProfileShape::mixture);
  // A single-scale lobe (GGX plastic) keeps the closed form, without trying the mixture: it
  // reproduces the samples far within kClosedFormAdequate (5 %).
  const FitResult ggx = fit_brdf(sample_table(AnisotropicGgx(plastic()), SynthGrid::utia()), FitOptions{});
  INFO(ggx.diagnostics.profile_reason);
  CHECK(ggx.diagnostics.profile_reason.rfind("student-t", 0) == 0);
  CHECK(ggx.diagnostics.profile_reason.find("not tried") != std::string::npos);
  CHECK(ggx.diagnostics.timings_seconds.count("em") == 1);
  CHECK(ggx.diagnostics.inner_iterations == 0);  // no EM ran
}

TEST_CASE("closed form: profile auto tries the mixture on noisy samples and keeps the closed form",
          "[fit][elliptical]") {
  // 12 % multiplicative noise: no model reproduces the samples within 5 %, so auto fits the
  // mixture too; it is not 10 % better than the closed form (both are at the noise), and the
  // closed form is kept, as its parameters from a student-t-only fit of the same table.
  NoiseOptions noise;
  noise.relative_sigma = 0.12;
  const BrdfTable table = sample_table(AnisotropicGgx(plastic()), SynthGrid::utia(), {}, noise, 11);
  const FitResult r = fit_brdf(table, FitOptions{});
  REQUIRE(r.diagnostics.status != FitStatus::failed);
  INFO(r.diagnostics.profile_reason);
  CHECK(r.diagnostics.quality.rel_rms_cos > 0.05);
  CHECK(r.diagnostics.profile_reason.rfind("student-t", 0) == 0);
  CHECK(r.diagnostics.profile_reason.find("against the mixture's") != std::string::npos);
  CHECK(r.diagnostics.inner_iterations > 0);  // the mixture's EM ran
  FitOptions closed_only;
  closed_only.profile = ProfileMode::student_t;
  const FitResult c = fit_brdf(table, closed_only);
  const DensityParameters& kept = r.parameters.lobes.at(0);
  const DensityParameters& alone = c.parameters.lobes.at(0);
  CHECK(kept.profile_beta == alone.profile_beta);
  CHECK(kept.profile_nu == alone.profile_nu);
  CHECK(r.parameters.rho_d[1] == c.parameters.rho_d[1]);
}

TEST_CASE("closed form: a Ward lobe takes the linear rise and predicts a held-out incidence; GGX keeps Schlick's",
          "[fit][elliptical]") {
  // A classic Ward fabric (its normalisation grows like 1 / sqrt(cos theta_i cos theta_o), slower
  // than a shadowed microfacet lobe) on the Mini-Diff-like layout, theta_i = 60 held out.
  WardParameters ward;
  ward.alpha_x = 0.5;
  ward.alpha_y = 0.35;
  ward.rho_s = {0.06, 0.06, 0.06};
  ward.rho_d = {0.55, 0.50, 0.40};
  ward.variant = WardVariant::classic;
  const AnisotropicWard fabric(ward);
  const AnisotropicGgx gloss(plastic());
  const auto goniometer = test::goniometer_holding_60;
  std::vector<BrdfSample> fabric_held, gloss_held;
  const BrdfTable fabric_table = goniometer(fabric, fabric_held);
  const BrdfTable gloss_table = goniometer(gloss, gloss_held);

  const FitResult automatic = fit_brdf(fabric_table, FitOptions{});
  FitOptions schlick_only;
  schlick_only.rise_exponent = RiseExponent::schlick;
  const FitResult fifth = fit_brdf(fabric_table, schlick_only);
  REQUIRE(automatic.diagnostics.status != FitStatus::failed);
  REQUIRE(fifth.diagnostics.status != FitStatus::failed);
  const double error_auto = held_out_error(FittedBrdf(automatic.parameters), fabric_held);
  const double error_fifth = held_out_error(FittedBrdf(fifth.parameters), fabric_held);
  INFO("fabric held-out relative RMS: auto " << error_auto << " (n = " << automatic.parameters.fresnel_exponent
       << "), n = 5 " << error_fifth << "; " << automatic.diagnostics.amplitude_reason);
  CHECK(automatic.parameters.fresnel_exponent == kLinearRiseExponent);
  CHECK(fifth.parameters.fresnel_exponent == kSchlickRiseExponent);
  CHECK(automatic.diagnostics.amplitude_reason.find("linear") != std::string::npos);
  CHECK(error_auto < 0.01);
  CHECK(error_auto < 0.25 * error_fifth);
  CHECK(automatic.parameters.rho_d[1] == Approx(0.50).epsilon(5e-3));

  const FitResult glossy = fit_brdf(gloss_table, FitOptions{});
  REQUIRE(glossy.diagnostics.status != FitStatus::failed);
  INFO(glossy.diagnostics.amplitude_reason);
  CHECK(glossy.parameters.fresnel_exponent == kSchlickRiseExponent);
  CHECK(held_out_error(FittedBrdf(glossy.parameters), gloss_held) < 0.003);
}

TEST_CASE("closed form: the rise term is (1 - c)^n, clamped, and a model's exponent is checked", "[model]") {
  for (double c : {0.0, 0.1, 0.37, 0.5, 0.9, 1.0}) {
    CHECK(rise_term(c, 5.0) == Approx(std::pow(1.0 - c, 5.0)).margin(1e-15));
    CHECK(rise_term(c, 1.0) == Approx(1.0 - c).margin(1e-15));
    CHECK(rise_term(c, 2.5) == Approx(std::pow(1.0 - c, 2.5)).margin(1e-15));
  }
  // Rounding can put k.h a hair outside [0, 1].
  CHECK(rise_term(1.0 + 1e-15, 1.0) == 0.0);
  CHECK(rise_term(-1e-15, 5.0) == 1.0);
  FitParameters p;
  p.lobes.push_back(DensityParameters{});
  p.fresnel_r0 = {0.3, 0.3, 0.3};
  p.fresnel_rise = {-0.3, -0.3, -0.3};
  p.fresnel_exponent = 1.0;
  CHECK(p.amplitude(0, 0.25) == Approx(0.3 * 0.25));  // b = -a: F = a c
  p.fresnel_exponent = 0.0;
  CHECK_THROWS_AS(FittedBrdf(p), InvalidArgument);
  p.fresnel_exponent = 11.0;
  CHECK_THROWS_AS(FittedBrdf(p), InvalidArgument);
  FitOptions o;
  o.amplitude = AmplitudeMode::schlick;
  o.rise_exponent = RiseExponent::linear;
  CHECK_THROWS_AS(o.validate(), InvalidArgument);
}

TEST_CASE("closed form: half vectors grouped by the caller give the same fit, bit for bit", "[fit][elliptical]") {
  // The closed-form shape groups the samples once per fit and hands the groups to every outer
  // iteration's fit: the fit must not depend on who grouped them.
  GgxParameters truth;
  truth.alpha_x = 0.3;
  truth.alpha_y = 0.12;
  truth.tangent_angle = 0.3;
  const std::vector<PreparedSample> prepared =
      prepare_samples(sample_table(AnisotropicGgx(truth), SynthGrid::utia())).samples;
  std::vector<ClosedFormSample> points;
  for (const PreparedSample& s : prepared) points.push_back(closed_form_point(s, s.value));
  ClosedFormSettings settings;
  settings.phi0 = 0.25;
  settings.alpha_x = 0.28;
  settings.alpha_y = 0.13;
  settings.refine_ratio = true;
  settings.refine_angle = true;
  settings.rise_exponents = {5.0, 1.0};
  const ClosedFormFit own = fit_closed_form(points, settings);
  const DirectionGroups groups = group_half_vectors(points);
  const ClosedFormFit given = fit_closed_form(points, settings, &groups);
  REQUIRE(own.valid);
  CHECK(given.valid);
  CHECK(given.beta == own.beta);
  CHECK(given.nu == own.nu);
  CHECK(given.kappa == own.kappa);
  CHECK(given.angle == own.angle);
  CHECK(given.error == own.error);
  CHECK(given.rise_exponent == own.rise_exponent);
  for (int c = 0; c < 3; ++c) CHECK(given.rho_d[c] == own.rho_d[c]);
}

TEST_CASE("closed form: the sums added two at a time are the sums added one by one", "[fit]") {
  // The binning and the trial sums read ClosedFormSums as pairs of doubles: every field must
  // land on its own lane (a pair read at the wrong offset mixes two sums).
  ClosedFormSums a, b;
  double* fields_a[] = {&a.wee, &a.we, &a.wev[0], &a.wev[1], &a.wev[2], &a.weeq,
                        &a.weeqq, &a.weq, &a.weqv[0], &a.weqv[1], &a.weqv[2]};
  double* fields_b[] = {&b.wee, &b.we, &b.wev[0], &b.wev[1], &b.wev[2], &b.weeq,
                        &b.weeqq, &b.weq, &b.weqv[0], &b.weqv[1], &b.weqv[2]};
  for (int k = 0; k < 11; ++k) {
    *fields_a[k] = 1.0 / (k + 3.0);
    *fields_b[k] = std::sqrt(k + 2.0);
  }
  ClosedFormSums sum = a;
  add_sums(sum, b);
  const double* fields_sum[] = {&sum.wee, &sum.we, &sum.wev[0], &sum.wev[1], &sum.wev[2], &sum.weeq,
                                &sum.weeqq, &sum.weq, &sum.weqv[0], &sum.weqv[1], &sum.weqv[2]};
  for (int k = 0; k < 11; ++k) CHECK(*fields_sum[k] == *fields_a[k] + *fields_b[k]);
  CHECK(sum_pair(a, 2)[0] == a.wev[2]);
  CHECK(sum_pair(a, 2)[1] == a.weeq);
  CHECK(sum_pair(a, 4)[1] == a.weqv[1]);
}

TEST_CASE("closed form: the three channels' paired sums fit as the sums of a channel list", "[fit][elliptical]") {
  // Channels {0, 1, 2} take the paired sums, any other list the sums one channel at a time; in
  // the order {2, 1, 0} the fit differs only by the order of adding the channels' errors.
  GgxParameters truth;
  truth.alpha_x = 0.25;
  truth.alpha_y = 0.1;
  truth.tangent_angle = 0.2;
  const std::vector<PreparedSample> prepared =
      prepare_samples(sample_table(AnisotropicGgx(truth), SynthGrid::utia())).samples;
  std::vector<ClosedFormSample> points;
  for (const PreparedSample& s : prepared) {
    // Distinct channels: a pair read at the wrong lane would fit another channel's values.
    points.push_back(closed_form_point(s, {s.value[0], 0.5 * s.value[1] + 0.01, 2.0 * s.value[2] + 0.03}));
  }
  ClosedFormSettings settings;
  settings.phi0 = 0.2;
  settings.alpha_x = 0.24;
  settings.alpha_y = 0.11;
  settings.refine_ratio = true;
  settings.rise_exponents = {5.0};
  const ClosedFormFit paired = fit_closed_form(points, settings);
  settings.channels = {2, 1, 0};
  const ClosedFormFit listed = fit_closed_form(points, settings);
  REQUIRE(paired.valid);
  REQUIRE(listed.valid);
  CHECK(paired.beta == Approx(listed.beta).epsilon(1e-5));
  CHECK(paired.nu == Approx(listed.nu).epsilon(1e-5));
  CHECK(paired.kappa == Approx(listed.kappa).margin(1e-5));
  CHECK(paired.error == Approx(listed.error).epsilon(1e-6));
  for (int c = 0; c < 3; ++c) CHECK(paired.rho_d[c] == Approx(listed.rho_d[c]).epsilon(1e-5));
}
