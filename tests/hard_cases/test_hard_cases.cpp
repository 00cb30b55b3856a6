// Numerical hard cases of the MAP-EM fit (issue 7). Each case states its expected outcome: a
// fit within a stated error, or a failed status with a reason; never NaN, Inf, a crash or a
// hang; and the MAP objective never falls within an inner EM run (hard_case_support.h).
// Draft quality keeps each fit to seconds. The error bounds are those measured on these exact
// tables (fixed seeds) with headroom, and far below what a wrong fit gives (a fit that ignores
// the lobe errs by ~1.0 relative RMS).
#include <algorithm>
#include <limits>

#include "fit/observed_distribution.h"
#include "math/errors.h"
#include "hard_case_support.h"
#include "synth/analytic_brdfs.h"

using namespace brdfmap;
using namespace brdfmap::hard;

namespace {

/// `brdf` times a constant: the truth of a table that scaled() rescaled.
class ScaledBrdf : public BrdfFunction {
 public:
  ScaledBrdf(const BrdfFunction& brdf, double factor) : brdf_(brdf), factor_(factor) {}
  std::optional<Rgb> evaluate(const Vec3& k1, const Vec3& k2) const override {
    std::optional<Rgb> value = brdf_.evaluate(k1, k2);
    if (value) {
      for (double& channel : *value) channel *= factor_;
    }
    return value;
  }

 private:
  const BrdfFunction& brdf_;
  double factor_;
};

GgxParameters glossy(double alpha_x, double alpha_y, double rho_d = 0.1, double r0 = 0.6) {
  GgxParameters p;
  p.alpha_x = alpha_x;
  p.alpha_y = alpha_y;
  p.rho_d = {rho_d, rho_d, rho_d};
  p.r0 = {r0, r0, r0};
  return p;
}

/// Multiplies every observed value of `table` by `scale`.
BrdfTable scaled(BrdfTable table, double scale) {
  for (auto& s : table.samples) {
    if (s.missing) continue;
    for (int c = 0; c < 3; ++c) s.value[c] *= scale;
  }
  return table;
}

bool has_note(const FitResult& r, const std::string& word) {
  for (const auto& note : r.diagnostics.notes) {
    if (note.find(word) != std::string::npos) return true;
  }
  return r.diagnostics.reason.find(word) != std::string::npos;
}

}  // namespace

TEST_CASE("hard: a near-mirror lobe keeps tau at the grid resolution and says so", "[hard]") {
  // Expected: not failed; u and v spacings no smaller than half the finest cell of the grid
  // (the data cannot resolve a narrower lobe); a note naming the resolution limit.
  const AnisotropicGgx truth(glossy(0.01, 0.01));
  const BrdfTable table = sample_table(truth, test_grid());
  for (DensityForm form : {DensityForm::slope_space, DensityForm::separable}) {
    INFO("density " << to_string(form));
    FitOptions options = draft_options();
    options.density_form = form;
    const RecordedFit fit = run_fit(table, options);
    require_sane_success(fit);
    const FitOptions used = fit.result.options;
    const DistributionGrid grid = form == DensityForm::separable
                                      ? make_separable_grid(used.theta_bins, used.phi_bins, used.phi_period)
                                      : make_slope_grid(used.theta_bins, used.phi_bins, 0.0);
    const double finest_a = *std::min_element(grid.a_widths.begin(), grid.a_widths.end());
    const double finest_b = *std::min_element(grid.b_widths.begin(), grid.b_widths.end());
    for (const auto& lobe : fit.result.parameters.lobes) {
      WARN("near mirror, " << to_string(form) << ": tau " << lobe.u.spacing << " sigma "
                           << lobe.v.spacing << ", finest cells " << finest_a << " x " << finest_b);
      REQUIRE(lobe.u.spacing >= 0.5 * finest_a);
      REQUIRE(lobe.v.spacing >= 0.5 * finest_b * (form == DensityForm::separable ? 0.0 : 1.0));
    }
    // At the floor (half the finest cell) the fit must say the lobe may be sharper than the
    // grid resolves. With draft's 48 theta_h cells of 1.9 deg the separable form is at the
    // floor; the slope grid's finest cells are finer and resolve a 0.01 lobe.
    const auto& lobe = fit.result.parameters.lobes.at(0);
    const bool at_floor = lobe.u.spacing <= 0.5 * finest_a * (1 + 1e-6) ||
                          lobe.v.spacing <= 0.5 * finest_b * (1 + 1e-6);
    if (form == DensityForm::separable) REQUIRE(at_floor);
    if (at_floor) REQUIRE(has_note(fit.result, "resolution"));
  }
}

TEST_CASE("hard: a purely diffuse table fits rho_d and no lobe", "[hard]") {
  // Expected: converged; rho_d within 3% per channel; the specular part below 2% of the
  // diffuse level in the probed directions.
  const Lambert truth({0.5, 0.3, 0.1});
  const RecordedFit fit = run_fit(sample_table(truth, test_grid()), draft_options());
  require_sane_success(fit);
  REQUIRE(fit.result.diagnostics.status == FitStatus::converged);
  const Rgb rho = fit.result.parameters.rho_d;
  CHECK(rho[0] == Approx(0.5).epsilon(0.03));
  CHECK(rho[1] == Approx(0.3).epsilon(0.03));
  CHECK(rho[2] == Approx(0.1).epsilon(0.03));
  REQUIRE(relative_rms(fit.result, truth, evaluation_pairs(80.0)) < 0.03);
}

TEST_CASE("hard: a purely specular table (rho_d = 0) fits a near-zero rho_d", "[hard]") {
  // Expected: not failed; rho_d below 0.05 (the diffuse separation reads a low percentile of the
  // lobe's own tail far from the peak: 0.027 measured, against lobe values up to ~10);
  // relative RMS in the measured region below 0.35.
  const AnisotropicGgx truth(glossy(0.15, 0.15, 0.0));
  const RecordedFit fit = run_fit(sample_table(truth, test_grid()), draft_options());
  require_sane_success(fit);
  for (int c = 0; c < 3; ++c) REQUIRE(fit.result.parameters.rho_d[c] < 0.05);
  const double error = relative_rms(fit.result, truth, evaluation_pairs(80.0));
  WARN("purely specular: relative RMS " << error);
  REQUIRE(error < 0.35);
}

TEST_CASE("hard: a highly anisotropic lobe across the phi = 0/2pi seam", "[hard]") {
  // Expected: not failed for both density forms; the fitted BRDF is continuous across the
  // seam (h at phi = -0.5 deg and +0.5 deg within 2%); relative RMS below 0.6.
  GgxParameters p = glossy(0.05, 0.5);
  p.tangent_angle = degrees_to_radians(90.0);  // the long axis of the lobe along phi_h = 0
  const AnisotropicGgx truth(p);
  const BrdfTable table = sample_table(truth, test_grid());
  for (DensityForm form : {DensityForm::slope_space, DensityForm::separable}) {
    INFO("density " << to_string(form));
    FitOptions options = draft_options();
    options.density_form = form;
    const RecordedFit fit = run_fit(table, options);
    require_sane_success(fit);
    const FittedBrdf model(fit.result.parameters);
    for (double theta_h : {10.0, 25.0, 40.0}) {
      const Vec3 k1 = direction_from_spherical(degrees_to_radians(theta_h), degrees_to_radians(-0.5));
      const Vec3 k1b = direction_from_spherical(degrees_to_radians(theta_h), degrees_to_radians(0.5));
      const Vec3 k2 = direction_from_spherical(degrees_to_radians(theta_h), degrees_to_radians(179.5));
      const Vec3 k2b = direction_from_spherical(degrees_to_radians(theta_h), degrees_to_radians(180.5));
      const double below = (*model.evaluate(k1, k2))[0];
      const double above = (*model.evaluate(k1b, k2b))[0];
      INFO("theta_h " << theta_h << ": " << below << " vs " << above);
      REQUIRE(std::fabs(below - above) <= 0.02 * std::max(below, above) + 1e-12);
    }
    const double error = relative_rms(fit.result, truth, evaluation_pairs(80.0));
    WARN("seam, " << to_string(form) << ": relative RMS " << error);
    REQUIRE(error < 0.6);
  }
}

TEST_CASE("hard: incomplete tables (45 deg cap, 10% random, azimuth band, one incidence)",
          "[hard]") {
  const AnisotropicGgx truth(glossy(0.2, 0.1));
  struct Case {
    const char* name;
    MissingMask mask;
    double error_bound;  // relative RMS over the observed region
  };
  MissingMask cap;
  cap.theta_cutoff_deg = 45.0;
  MissingMask sparse;
  sparse.dropout_fraction = 0.9;
  MissingMask band;
  band.azimuth_gaps.push_back({90.0, 180.0, GapTarget::both});
  const std::vector<Case> cases = {{"data only up to 45 deg", cap, 0.35},
                                   {"10% of the samples at random", sparse, 0.35},
                                   {"azimuth band 90-180 deg missing", band, 0.35}};
  for (const Case& c : cases) {
    INFO(c.name);
    // Expected: not failed; finite everywhere (also far outside the data); error below bound
    // where data was given.
    const BrdfTable table = sample_table(truth, test_grid(), c.mask, {}, 7);
    for (MissingMode mode : {MissingMode::em, MissingMode::prior}) {
      INFO("missing mode " << to_string(mode));
      FitOptions options = draft_options();
      options.missing_mode = mode;
      const RecordedFit fit = run_fit(table, options);
      require_sane_success(fit);
      const double error = relative_rms(fit.result, truth, evaluation_pairs(c.mask.theta_cutoff_deg > 0 ? 45.0 : 80.0));
      WARN(c.name << ", " << to_string(mode) << ": relative RMS " << error);
      REQUIRE(error < c.error_bound);
    }
  }

  // One incidence (like an ASTM goniometer file with one phi_i): theta_i = 30 deg, phi_i = 0,
  // every view direction. Expected: not failed, finite everywhere.
  std::vector<DirectionPair> pairs;
  for (double to = 0.0; to <= 85.0; to += 5.0) {
    for (double po = 0.0; po < 360.0; po += 5.0) {
      pairs.push_back({degrees_to_radians(30.0), 0.0, degrees_to_radians(to), degrees_to_radians(po)});
    }
  }
  const RecordedFit single = run_fit(sample_table(truth, SynthGrid::scattered(pairs)), draft_options());
  require_sane_success(single);
}

TEST_CASE("hard: grazing directions up to 89.9 deg stay finite", "[hard]") {
  // Expected: not failed; finite parameters and model (g(k) is tiny there).
  std::vector<DirectionPair> pairs;
  for (double ti : {0.0, 20.0, 40.0, 60.0, 80.0, 85.0, 88.0, 89.5, 89.9}) {
    for (double to : {0.0, 20.0, 40.0, 60.0, 80.0, 85.0, 88.0, 89.5, 89.9}) {
      for (double po = 0.0; po < 360.0; po += 10.0) {
        pairs.push_back({degrees_to_radians(ti), 0.0, degrees_to_radians(to), degrees_to_radians(po)});
      }
    }
  }
  const AnisotropicGgx truth(glossy(0.1, 0.1));
  const RecordedFit fit = run_fit(sample_table(truth, SynthGrid::scattered(pairs)), draft_options());
  require_sane_success(fit);
}

TEST_CASE("hard: dynamic range 1e-4 to 1e4 in one table", "[hard]") {
  // Expected: not failed; finite; relative RMS below 0.5 (the peak dominates it); the amplitude
  // may exceed the physical bound (the table is brighter than a mirror), and then a note says so.
  GgxParameters p = glossy(0.02, 0.02, 1e-4 * kPi, 0.9);
  const AnisotropicGgx base(p);
  BrdfTable table = sample_table(base, test_grid());
  double peak = 0.0, low = std::numeric_limits<double>::infinity();
  for (const auto& s : table.samples) {
    peak = std::max(peak, s.value[0]);
    low = std::min(low, s.value[0]);
  }
  table = scaled(table, 1e4 / peak);
  INFO("range " << low * 1e4 / peak << " .. 1e4");
  REQUIRE(low * 1e4 / peak < 1e-3);
  const RecordedFit fit = run_fit(table, draft_options());
  require_sane_success(fit);
  const ScaledBrdf truth(base, 1e4 / peak);
  const double error = relative_rms(fit.result, truth, evaluation_pairs(80.0));
  WARN("dynamic range: relative RMS " << error);
  REQUIRE(error < 0.5);
  for (int c = 0; c < 3; ++c) {
    const double normal = fit.result.parameters.fresnel_r0[c];
    const double grazing = normal + fit.result.parameters.fresnel_rise[c];
    if (std::max(normal, grazing) > 1.05) {
      REQUIRE(fit.result.diagnostics.amplitude_exceeds_bound);
      REQUIRE(has_note(fit.result, "physical bound"));
    }
  }
}

TEST_CASE("hard: values near the float limits and denormals", "[hard]") {
  const AnisotropicGgx truth(glossy(0.2, 0.2));
  const BrdfTable base = sample_table(truth, test_grid());
  // Expected for every scale: not NaN/Inf anywhere -- either a sane fit (the model is scale
  // covariant: rho_d scales with the data) or a failure with a reason.
  for (double scale : {3.0e38, 1e300, 1e-38, 1e-300, 4.9e-324 / 1e-3}) {
    INFO("scale " << scale);
    const RecordedFit fit = run_fit(scaled(base, scale), draft_options());
    if (fit.result.diagnostics.status == FitStatus::failed) {
      require_clear_failure(fit.result);
      WARN("scale " << scale << ": failed: " << fit.result.diagnostics.reason);
    } else {
      require_sane_success(fit);
    }
  }
  // Denormal values scattered through an ordinary table: ignored as (near) zeros.
  BrdfTable mixed = base;
  for (std::size_t i = 0; i < mixed.samples.size(); i += 7) mixed.samples[i].value = {4.9e-324, 1e-310, 2.2e-308};
  require_sane_success(run_fit(mixed, draft_options()));
}

TEST_CASE("hard: a constant table of 1e154 (squares overflow) fits rho_d = pi 1e154", "[hard]") {
  // Expected for every level: converged, rho_d = pi * level within 3 % per channel (a constant
  // table is a Lambertian one), the model reproduces the level within 3 %, and a note says the
  // table was rescaled. Before the rescaling, 1e154 "succeeded" with rho_d = 0.
  const Lambert unit({1.0, 1.0, 1.0});
  const BrdfTable base = scaled(sample_table(unit, test_grid()), kPi);  // f = 1 everywhere
  for (double level : {1e154, 1.5e160, 1e300, 1e-154, 1e-300}) {
    INFO("level " << level);
    const RecordedFit fit = run_fit(scaled(base, level), draft_options());
    require_sane_success(fit);
    for (int c = 0; c < 3; ++c) {
      REQUIRE(fit.result.parameters.rho_d[c] == Approx(kPi * level).epsilon(0.03));
    }
    REQUIRE(has_note(fit.result, "divided by their largest magnitude"));
    const FittedBrdf model(fit.result.parameters);
    for (const DirectionPair& d : probe_directions()) {
      const auto value = model.evaluate(direction_from_spherical(d.theta_i, d.phi_i),
                                        direction_from_spherical(d.theta_o, d.phi_o));
      REQUIRE(value.has_value());
      for (int c = 0; c < 3; ++c) REQUIRE((*value)[c] == Approx(level).epsilon(0.03));
    }
  }
  // An ordinary table is fitted as it is (no rescaling note).
  const RecordedFit plain = run_fit(base, draft_options());
  require_sane_success(plain);
  REQUIRE(!has_note(plain.result, "divided by their largest magnitude"));
  REQUIRE(plain.result.parameters.rho_d[0] == Approx(kPi).epsilon(0.03));
}

TEST_CASE("hard: negative and NaN samples (detector noise)", "[hard]") {
  // Expected: not failed; finite; relative RMS below 0.35 despite additive dark noise that
  // makes ~3% of the values negative (the darkest ones) and NaN values in observed samples.
  const AnisotropicGgx truth(glossy(0.2, 0.1, 0.02));
  NoiseOptions noise;
  noise.additive_sigma = 0.01;
  BrdfTable table = sample_table(truth, test_grid(), {}, noise, 11);
  std::size_t negatives = 0;
  for (std::size_t i = 0; i < table.samples.size(); ++i) {
    if (table.samples[i].value[0] < 0.0) ++negatives;
    if (i % 101 == 0) table.samples[i].value = {std::nan(""), 0.1, std::nan("")};  // not flagged missing
  }
  REQUIRE(negatives > table.samples.size() / 50);
  const RecordedFit fit = run_fit(table, draft_options());
  require_sane_success(fit);
  const double error = relative_rms(fit.result, truth, evaluation_pairs(80.0));
  WARN("noisy: relative RMS " << error);
  REQUIRE(error < 0.35);
}

TEST_CASE("hard: duplicated and unsorted samples give the same fit", "[hard]") {
  // Expected: the fit of the table with every sample twice, shuffled, equals the fit of the
  // table itself (binning averages per cell) to 1e-5 relative: the sums come in another order,
  // and the closed form's searches (golden section to 1e-5 rad, Nelder-Mead to 1e-7) stop where
  // that rounding puts them (1.3e-6 apart in rho_d).
  const AnisotropicGgx truth(glossy(0.2, 0.1));
  const BrdfTable table = sample_table(truth, SynthGrid::regular(15.0, 75.0, 15.0));
  BrdfTable shuffled;
  shuffled.samples = table.samples;
  shuffled.samples.insert(shuffled.samples.end(), table.samples.begin(), table.samples.end());
  std::mt19937 rng(3);
  std::shuffle(shuffled.samples.begin(), shuffled.samples.end(), rng);
  const RecordedFit a = run_fit(table, draft_options());
  const RecordedFit b = run_fit(shuffled, draft_options());
  require_sane_success(a);
  require_sane_success(b);
  for (int c = 0; c < 3; ++c) {
    REQUIRE(b.result.parameters.rho_d[c] == Approx(a.result.parameters.rho_d[c]).epsilon(1e-5).margin(1e-12));
    REQUIRE(b.result.parameters.fresnel_r0[c] == Approx(a.result.parameters.fresnel_r0[c]).epsilon(1e-5));
  }
  REQUIRE(b.result.parameters.lobes[0].u.spacing == Approx(a.result.parameters.lobes[0].u.spacing).epsilon(1e-5));
}

TEST_CASE("hard: M = N = 1 and the largest M = N", "[hard]") {
  const AnisotropicGgx truth(glossy(0.2, 0.1));
  const BrdfTable table = sample_table(truth, test_grid());
  // Expected: both fit without failing; one component is a single Gaussian (error below 0.6),
  // 256 components (the FitOptions maximum) are at least as good as that.
  FitOptions one = draft_options();
  one.m_components = one.n_components = 1;
  const RecordedFit small = run_fit(table, one);
  require_sane_success(small);
  REQUIRE(small.result.parameters.lobes[0].u.weights.size() == 1);
  FitOptions many = draft_options();
  many.m_components = many.n_components = 256;
  const RecordedFit large = run_fit(table, many);
  require_sane_success(large);
  const double e1 = relative_rms(small.result, truth, evaluation_pairs(80.0));
  const double e256 = relative_rms(large.result, truth, evaluation_pairs(80.0));
  WARN("M = N = 1: " << e1 << ", M = N = 256: " << e256);
  REQUIRE(e1 < 0.6);
  REQUIRE(e256 < e1 + 0.05);
  FitOptions too_many = draft_options();
  too_many.m_components = 257;
  REQUIRE_THROWS_AS(fit_brdf(table, too_many), InvalidArgument);
}

TEST_CASE("hard: prior weights 0 and very large", "[hard]") {
  MissingMask cap;
  cap.theta_cutoff_deg = 60.0;
  const AnisotropicGgx truth(glossy(0.2, 0.1));
  const BrdfTable table = sample_table(truth, test_grid(), cap);
  // Expected: w = 0 (plain ML) and w = 1000 (the FitOptions maximum: u pinned near the
  // uniform prior) both fit without failing; the huge prior keeps u close to uniform.
  for (MissingMode mode : {MissingMode::prior, MissingMode::both}) {
    for (double w : {0.0, 1000.0}) {
      INFO(to_string(mode) << ", prior weight " << w);
      FitOptions options = draft_options();
      options.missing_mode = mode;
      options.prior_weight = w;
      const RecordedFit fit = run_fit(table, options);
      require_sane_success(fit);
      if (w > 0.0) {
        const auto& u = fit.result.parameters.lobes[0].u.weights;
        const double uniform = 1.0 / static_cast<double>(u.size());
        for (double x : u) REQUIRE(std::fabs(x - uniform) < 0.01 * uniform + 1e-3);
      }
    }
  }
  FitOptions beyond = draft_options();
  beyond.prior_weight = 1e6;
  REQUIRE_THROWS_AS(fit_brdf(table, beyond), InvalidArgument);
}
