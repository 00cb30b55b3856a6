// The robust log-ratio stage (fit/log_ratio_fit.h, fit/real_data_refinement.h), the coated body
// (model/body_reflection.h), the fit verdict (fit/quality_verdict.h), on goniometer-like tables of
// a coated-paint truth outside the model's family (synth/coated_paint.h).
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "fit/diffuse_separation.h"
#include "fit/fit_quality.h"
#include "fit/fitter.h"
#include "fit/log_ratio_fit.h"
#include "fit/log_ratio_profile.h"
#include "fit/quality_verdict.h"
#include "fit/real_data_refinement.h"
#include "fit/robust_loss.h"
#include "fit/shared_rise.h"
#include "math/errors.h"
#include "model/body_reflection.h"
#include "model/fitted_brdf.h"
#include "synth/analytic_brdfs.h"
#include "synth/coated_paint.h"
#include "table/brdf_table.h"

using namespace brdfmap;

namespace {

/// A goniometer-like scan: the given incidences at phi_i = 180 deg, theta_o 0-75 by 2.5 deg,
/// phi_o 0-350 by 10 deg (one phi_i, as a Mini-Diff writes).
BrdfTable goniometer_table(const BrdfFunction& truth, const std::vector<double>& incidences_deg) {
  BrdfTable table;
  table.isotropic = true;
  table.metadata["isotropy_declared"] = "yes";
  for (double ti : incidences_deg) {
    for (int io = 0; io <= 30; ++io) {
      for (int jo = 0; jo < 36; ++jo) {
        BrdfSample s;
        s.theta_i = degrees_to_radians(ti);
        s.phi_i = kPi;
        s.theta_o = degrees_to_radians(2.5 * io);
        s.phi_o = degrees_to_radians(10.0 * jo);
        s.value = truth.evaluate(direction_from_spherical(s.theta_i, s.phi_i),
                                 direction_from_spherical(s.theta_o, s.phi_o))
                      .value();
        table.samples.push_back(s);
      }
    }
  }
  return table;
}

std::vector<PreparedSample> prepared(const BrdfTable& table) {
  std::vector<PreparedSample> out;
  for (const BrdfSample& s : table.samples) {
    PreparedSample p;
    p.k1 = direction_from_spherical(s.theta_i, s.phi_i);
    p.k2 = direction_from_spherical(s.theta_o, s.phi_o);
    if (p.k1.z <= 1e-6 || p.k2.z <= 1e-6) continue;
    p.h = half_vector(p.k1, p.k2);
    p.theta_i = s.theta_i;
    p.phi_i = s.phi_i;
    p.theta_o = s.theta_o;
    p.phi_o = s.phi_o;
    p.cos_d = std::clamp(p.k1.dot(p.h), 0.0, 1.0);
    p.weight = p.k1.z * p.k1.z;
    p.value = s.value;
    out.push_back(p);
  }
  return out;
}

/// RMS of ln((f + 1e-3) / (m + 1e-3)) of `model` against `table` (all channels).
double log_ratio_rms(const BrdfFunction& model, const BrdfTable& table) {
  double sum = 0.0;
  int n = 0;
  for (const BrdfSample& s : table.samples) {
    const Vec3 k1 = direction_from_spherical(s.theta_i, s.phi_i), k2 = direction_from_spherical(s.theta_o, s.phi_o);
    if (k1.z <= 1e-6 || k2.z <= 1e-6) continue;
    const Rgb f = model.evaluate(k1, k2).value();
    for (int c = 0; c < 3; ++c) {
      const double r = log_ratio(f[c], s.value[c], 1e-3);
      sum += r * r;
      ++n;
    }
  }
  return std::sqrt(sum / n);
}

CoatedPaintParameters paint() {
  CoatedPaintParameters p;
  p.eta = 1.5;
  p.alpha = 0.08;
  p.rho_d = {0.30, 0.15, 0.05};
  return p;
}

/// The coated paint on the goniometer layout (theta_i 0, 20, 40, 60 deg) and a log-ratio fit of
/// it from a grey start, the fit the verdict tests judge.
struct FittedPaint {
  BrdfTable table;
  FitParameters parameters;
};
FittedPaint fitted_paint() {
  FittedPaint out;
  out.table = goniometer_table(CoatedPaint(paint()), {0.0, 20.0, 40.0, 60.0});
  LogRatioModel start;
  start.rho_d = {0.2, 0.2, 0.2};
  const LogRatioFit fit = fit_log_ratio(prepared(out.table), {}, start, LogRatioSettings{});
  REQUIRE(fit.valid);
  out.parameters = fit.model.to_parameters();
  return out;
}

/// The instrument artifact of real scans: one wavelength column stays bright at theta_i = 60,
/// theta_o 65-75 deg in the plane of incidence and beside it, while the others fall.
void add_grazing_artifact(BrdfTable& table, int channel) {
  for (BrdfSample& s : table.samples) {
    const double ti = radians_to_degrees(s.theta_i), to = radians_to_degrees(s.theta_o);
    const double po = radians_to_degrees(s.phi_o);
    const bool forward = po <= 40.0 + 1e-9 || po >= 320.0 - 1e-9;
    if (std::abs(ti - 60.0) < 1e-6 && to >= 65.0 - 1e-9 && forward) s.value[channel] = 8.0;
  }
}

}  // namespace

TEST_CASE("body reflection: lambert is exactly 1, coated is 1 at normal incidence, reciprocal and falls off",
          "[log_ratio]") {
  BodyReflection lambert;
  CHECK(lambert.factor(0.3, 0.01) == 1.0);
  BodyReflection coated{BodyKind::coated, 0.7};
  CHECK(coated.factor(1.0, 1.0) == 1.0);
  CHECK(coated.factor(0.2, 0.9) == coated.factor(0.9, 0.2));
  CHECK(coated.transmission(0.0) == Approx(0.3).epsilon(1e-12));
  CHECK(coated.factor(0.1, 0.1) < coated.factor(0.5, 0.5));
  CHECK_THROWS_AS(validate_body(BodyReflection{BodyKind::coated, 1.5}), InvalidArgument);
  CHECK(parse_body_kind(to_string(BodyKind::coated)) == BodyKind::coated);
}

TEST_CASE("body reflection: shadowed is 1 where either direction is normal, reciprocal, falls where both graze",
          "[log_ratio]") {
  const BodyReflection shadowed{BodyKind::shadowed, 0.6};
  CHECK(parse_body_kind(to_string(BodyKind::shadowed)) == BodyKind::shadowed);
  for (double c : {0.0, 0.1, 0.5, 0.9, 1.0}) {
    // A scan at normal incidence (or a view along the normal) sees Lambert's body at every angle:
    // unlike the coated product, which falls on either side alone.
    CHECK(shadowed.factor(1.0, c) == 1.0);
    CHECK(shadowed.factor(c, 1.0) == 1.0);
    for (double d : {0.0, 0.3, 0.7}) {
      CHECK(shadowed.factor(c, d) == shadowed.factor(d, c));
      CHECK(shadowed.factor(c, d) >= 0.0);
      CHECK(shadowed.factor(c, d) <= 1.0);
    }
  }
  CHECK(shadowed.factor(0.0, 0.0) == Approx(0.4).epsilon(1e-12));
  CHECK(shadowed.factor(0.5, 0.26) < shadowed.factor(0.77, 0.26));  // theta_i 60 below 40 at theta_o 75
  CHECK(BodyReflection{BodyKind::coated, 0.6}.factor(1.0, 0.26) < 1.0);
  CHECK_THROWS_AS(validate_body(BodyReflection{BodyKind::shadowed, -0.1}), InvalidArgument);
}

TEST_CASE("robust losses: weight 1 at 0, below kDownWeighted far out, squared never down-weights", "[log_ratio]") {
  for (RobustLoss loss : {RobustLoss::soft_l1, RobustLoss::huber, RobustLoss::cauchy}) {
    CHECK(robust_weight(loss, 0.0, 0.3) == 1.0);
    CHECK(robust_weight(loss, 2.0, 0.3) < kDownWeighted);
    CHECK(robust_rho(loss, 0.01, 0.3) == Approx(1e-4).epsilon(1e-3));
    CHECK(parse_robust_loss(to_string(loss)) == loss);
  }
  CHECK(robust_weight(RobustLoss::squared, 5.0, 0.3) == 1.0);
}

TEST_CASE("the log-ratio model evaluates as FittedBrdf does with its parameters", "[log_ratio]") {
  const BodyKind body = GENERATE(BodyKind::coated, BodyKind::shadowed);
  LogRatioModel m;
  m.alpha = 0.13;
  m.grazing = 0.6;
  m.body = body;
  m.rho_d = {0.2, 0.1, 0.05};
  m.normal = {0.04, 0.05, 0.06};
  m.grazing_amplitude = {0.9, 0.5, 0.2};
  const FittedBrdf brdf(m.to_parameters());
  const BrdfTable table = goniometer_table(CoatedPaint(paint()), {0.0, 35.0, 70.0});
  for (const PreparedSample& s : prepared(table)) {
    const Rgb a = m.value(s), b = brdf.evaluate(s.k1, s.k2).value();
    for (int c = 0; c < 3; ++c) REQUIRE(a[c] == Approx(b[c]).epsilon(1e-9));
  }
}

TEST_CASE("coated paint with a grazing artifact: default fit keeps rho_d within 10 % and predicts a held-out incidence",
          "[log_ratio]") {
  const CoatedPaint truth(paint());
  BrdfTable train = goniometer_table(truth, {0.0, 20.0, 60.0});
  add_grazing_artifact(train, 0);
  const BrdfTable held = goniometer_table(truth, {40.0});
  const FitResult fit = fit_brdf(train, FitOptions{});
  REQUIRE(fit.diagnostics.status != FitStatus::failed);
  const FitParameters& p = fit.parameters;
  for (int c = 0; c < 3; ++c) CHECK(p.rho_d[c] == Approx(paint().rho_d[c]).epsilon(0.10));
  CHECK(fit.diagnostics.log_ratio.taken);
  // Stated bound: the held-out incidence within 0.08 in log ratio (8 % typical).
  const double held_log = log_ratio_rms(FittedBrdf(p), held);
  CHECK(held_log < 0.08);
  // F <= 1 everywhere, the artifact seen where it is.
  CHECK_FALSE(fit.diagnostics.verdict.amplitude_above_one);
  const DownWeightedSamples& dw = fit.diagnostics.log_ratio.down_weighted;
  CHECK(dw.per_channel[0] >= 20);
  CHECK(dw.theta_i_min_deg == 60.0);
  CHECK(dw.theta_o_min_deg == 60.0);
}

TEST_CASE("the robust loss ignores a corrupted column that least squares on the log ratio follows", "[log_ratio]") {
  const CoatedPaint truth(paint());
  const BrdfTable clean = goniometer_table(truth, {0.0, 20.0, 40.0, 60.0});
  BrdfTable corrupted = clean;
  int corrupted_values = 0;
  // A hot detector column: channel 1 of every sample at phi_o 90-150 deg reads 20x.
  for (BrdfSample& s : corrupted.samples) {
    const double po = radians_to_degrees(s.phi_o);
    if (po > 85.0 && po < 155.0 && s.theta_o > 0.0) {
      s.value[1] *= 20.0;
      ++corrupted_values;
    }
  }
  LogRatioModel start;
  start.rho_d = {0.2, 0.2, 0.2};
  start.body = BodyKind::coated;
  start.grazing = 0.5;
  LogRatioSettings robust;
  robust.body = BodyKind::coated;
  LogRatioSettings squared = robust;
  squared.loss = RobustLoss::squared;
  const std::vector<PreparedSample> samples = prepared(corrupted);
  const LogRatioFit a = fit_log_ratio(samples, {}, start, robust);
  const LogRatioFit b = fit_log_ratio(samples, {}, start, squared);
  REQUIRE(a.valid);
  REQUIRE(b.valid);
  const double robust_error = log_ratio_rms(FittedBrdf(a.model.to_parameters()), clean);
  const double squared_error = log_ratio_rms(FittedBrdf(b.model.to_parameters()), clean);
  CHECK(a.model.rho_d[1] == Approx(paint().rho_d[1]).epsilon(0.10));
  CHECK(robust_error < 0.1);
  CHECK(squared_error > 2.0 * robust_error);
  RealDataStageSettings report_settings;
  const DownWeightedSamples dw = find_down_weighted(samples, a.model.to_parameters(), report_settings);
  CHECK(dw.per_channel[1] >= static_cast<std::size_t>(0.9 * corrupted_values));
  CHECK(dw.per_channel[0] + dw.per_channel[2] < static_cast<std::size_t>(0.05 * corrupted_values));
}

TEST_CASE("the verdict flags a deliberately lost diffuse and passes the fit it was taken from", "[log_ratio]") {
  const FittedPaint paint_fit = fitted_paint();
  const BrdfTable& table = paint_fit.table;
  const FitParameters& good = paint_fit.parameters;
  const QualityVerdict pass = judge_fit(table, good, assess_fit_quality(table, FittedBrdf(good)));
  CHECK(pass.line.empty());
  CHECK_FALSE(pass.diffuse_lost);
  FitParameters lost = good;
  lost.rho_d = {0.0, 0.0, 0.004};
  const FitQuality q = assess_fit_quality(table, FittedBrdf(lost));
  const QualityVerdict v = judge_fit(table, lost, q);
  CHECK(v.diffuse_lost);
  CHECK(v.misses_rows);
  // The fitter hands the verdict the floor it estimated already: the same verdict.
  const QualityVerdict given = judge_fit(table, lost, q, estimate_diffuse_albedo(table));
  CHECK(given.measured_floor == v.measured_floor);
  CHECK(given.line == v.line);
  CHECK(given.diffuse_lost);
  CHECK(v.line.find("the diffuse is lost") != std::string::npos);
  CHECK(v.line.find("misses its own rows") != std::string::npos);
  // The older log(1 + f cos) measure stays small on the same fit: it cannot see the loss.
  CHECK(q.log_rms < 0.05);
  CHECK(q.log_ratio_rms > 1.0);
}

TEST_CASE("the verdict names samples that read dark beside a lit peak and what they cost", "[log_ratio]") {
  // A coated paint measured as a goniometer does, and the same table with three rows beside the
  // theta_i = 60 deg peak read as 0 in every channel (a detector in the beam's path).
  const FittedPaint paint_fit = fitted_paint();
  const BrdfTable& table = paint_fit.table;
  const FitParameters& parameters = paint_fit.parameters;
  const QualityVerdict clean = judge_fit(table, parameters, assess_fit_quality(table, FittedBrdf(parameters)));
  CHECK(clean.dark.samples == 0);
  CHECK(clean.line.find("dark") == std::string::npos);
  BrdfTable blocked = table;
  int darkened = 0;
  for (BrdfSample& s : blocked.samples) {
    const bool beside_peak = std::abs(radians_to_degrees(s.theta_i) - 60.0) < 1e-6 &&
                             std::abs(radians_to_degrees(s.theta_o) - 60.0) < 1e-6 &&
                             (std::abs(radians_to_degrees(s.phi_o) - 10.0) < 1e-6 ||
                              std::abs(radians_to_degrees(s.phi_o) - 20.0) < 1e-6 ||
                              std::abs(radians_to_degrees(s.phi_o) - 350.0) < 1e-6);
    if (!beside_peak) continue;
    REQUIRE(std::max({s.value[0], s.value[1], s.value[2]}) > kDarkPrediction);  // lit in the truth
    s.value = {0.0, 0.0, 0.0};
    ++darkened;
  }
  REQUIRE(darkened == 3);
  const FitQuality q = assess_fit_quality(blocked, FittedBrdf(parameters));
  const QualityVerdict v = judge_fit(blocked, parameters, q);
  CHECK(v.dark.samples == 3);
  CHECK(v.dark.max_measured == 0.0);
  CHECK(v.dark.predicted_min > kDarkPrediction);
  CHECK(v.dark.theta_i_min_deg == Approx(60.0));
  CHECK(v.dark.theta_o_max_deg == Approx(60.0));
  // Three rows of 4,464 hold most of the table's squared log ratio; without them the fit is
  // as good as on the clean table.
  CHECK(v.dark.share > 0.5);
  CHECK(v.dark.log_ratio_rms_without < 0.05);
  CHECK(q.log_ratio_rms > 3.0 * v.dark.log_ratio_rms_without);
  CHECK(v.line.find("3 samples read dark in every channel") != std::string::npos);
  CHECK(v.line.find("without them") != std::string::npos);
}

TEST_CASE("truths outside the family (two-scale roughness, a detector aperture): rho_d and a held-out incidence",
          "[log_ratio]") {
  CoatedPaintParameters two_scale = paint();
  two_scale.second_weight = 0.3;
  two_scale.alpha_2 = 0.3;
  CoatedPaintParameters aperture = paint();
  aperture.alpha = 0.04;
  aperture.aperture = degrees_to_radians(2.0);
  for (const CoatedPaintParameters& p : {two_scale, aperture}) {
    INFO("second weight " << p.second_weight << ", aperture " << p.aperture);
    const CoatedPaint truth(p);
    const FitResult fit = fit_brdf(goniometer_table(truth, {0.0, 20.0, 60.0}), FitOptions{});
    REQUIRE(fit.diagnostics.status != FitStatus::failed);
    for (int c = 0; c < 3; ++c) CHECK(fit.parameters.rho_d[c] == Approx(p.rho_d[c]).epsilon(0.10));
    // Stated bound: the held-out incidence within 0.15 in log ratio (one GGX lobe cannot draw a
    // second roughness scale or a blurred peak exactly).
    CHECK(log_ratio_rms(FittedBrdf(fit.parameters), goniometer_table(truth, {40.0})) < 0.15);
    CHECK_FALSE(fit.diagnostics.verdict.amplitude_above_one);
  }
}

TEST_CASE("a current model with F above 1 gives way to a bounded candidate that predicts as well", "[log_ratio]") {
  const CoatedPaint truth(paint());
  const BrdfTable table = goniometer_table(truth, {0.0, 20.0, 40.0, 60.0});
  const std::vector<PreparedSample> samples = prepared(table);
  LogRatioModel m;
  m.rho_d = paint().rho_d;
  m.body = BodyKind::coated;
  LogRatioSettings settings;
  const LogRatioFit fit = fit_log_ratio(samples, {}, m, settings);
  REQUIRE(fit.valid);
  RealDataStageSettings stage;
  stage.measured_floor = paint().rho_d;
  // The same model with its amplitude doubled and its lobe halved: nearly the same values, F > 1.
  FitParameters over = fit.model.to_parameters();
  for (int c = 0; c < 3; ++c) {
    over.fresnel_r0[c] *= 1.0;
    over.fresnel_rise[c] = 1.5 - over.fresnel_r0[c];
  }
  const RealDataDecision d = refine_for_real_data(samples, over, stage);
  INFO(d.report.reason);
  CHECK(d.report.ran);
  CHECK(d.report.taken);
  CHECK(d.report.reason.find("F exceeds 1") != std::string::npos);
  // The same model within the bounds is not replaced by a candidate no better than it.
  const RealDataDecision kept = refine_for_real_data(samples, fit.model.to_parameters(), stage);
  CHECK_FALSE(kept.report.taken);
}

TEST_CASE("the log-ratio stage keeps a requested profile or turned off: the fit is the pipeline's", "[log_ratio]") {
  const BrdfTable table = goniometer_table(CoatedPaint(paint()), {0.0, 20.0, 40.0, 60.0});
  FitOptions mixture;
  mixture.profile = ProfileMode::mixture;
  mixture.max_outer_iterations = 2;
  const FitResult a = fit_brdf(table, mixture);
  CHECK_FALSE(a.diagnostics.log_ratio.ran);
  CHECK(a.diagnostics.log_ratio.reason.rfind("not run", 0) == 0);
  CHECK(a.parameters.body.kind == BodyKind::lambert);
  FitOptions off;
  off.log_ratio_stage = LogRatioStage::off;
  const FitResult b = fit_brdf(table, off);
  CHECK_FALSE(b.diagnostics.log_ratio.taken);
  CHECK(b.parameters.body.kind == BodyKind::lambert);
  // The default fit of the same table takes the stage's model and is better on the log ratio.
  const FitResult c = fit_brdf(table, FitOptions{});
  CHECK(c.diagnostics.log_ratio.taken);
  CHECK(c.diagnostics.quality.log_ratio_rms < b.diagnostics.quality.log_ratio_rms);
}

TEST_CASE("a default fit never keeps F above 1: a table the free amplitude fits with F = 1.6", "[log_ratio]") {
  // A GGX lobe with a flat amplitude of 1.6 over a grey body, with a deterministic +-4 %
  // ripple: the pipeline's free amplitude draws it far better than any F <= 1 can (held-out
  // rows several times better), yet the default fit must stay within the bound.
  LogRatioModel m;
  m.rho_d = {0.2, 0.2, 0.2};
  m.alpha = 0.15;
  FitParameters truth = m.to_parameters();
  truth.fresnel_r0 = {1.6, 1.6, 1.6};
  truth.fresnel_rise = {0.0, 0.0, 0.0};
  BrdfTable table = goniometer_table(FittedBrdf(truth), {0.0, 20.0, 40.0, 60.0});
  for (std::size_t j = 0; j < table.samples.size(); ++j) {
    for (int c = 0; c < 3; ++c) table.samples[j].value[c] *= 1.0 + 0.04 * std::sin(1.7 * static_cast<double>(3 * j + c));
  }
  FitOptions free_pipeline;
  free_pipeline.log_ratio_stage = LogRatioStage::off;
  const FitResult pipeline = fit_brdf(table, free_pipeline);
  REQUIRE(pipeline.diagnostics.status != FitStatus::failed);
  double pipeline_f = 0.0;
  for (int c = 0; c < 3; ++c) {
    pipeline_f = std::max({pipeline_f, pipeline.parameters.fresnel_r0[c],
                           pipeline.parameters.fresnel_r0[c] + pipeline.parameters.fresnel_rise[c]});
  }
  REQUIRE(pipeline_f > 1.2);  // the case is one where the pipeline breaks the bound
  const FitResult fit = fit_brdf(table, FitOptions{});
  REQUIRE(fit.diagnostics.status != FitStatus::failed);
  INFO(fit.diagnostics.log_ratio.reason);
  CHECK(fit.diagnostics.log_ratio.taken);
  for (int c = 0; c < 3; ++c) {
    CHECK(fit.parameters.fresnel_r0[c] <= 1.0 + 1e-9);
    CHECK(fit.parameters.fresnel_r0[c] + fit.parameters.fresnel_rise[c] <= 1.0 + 1e-9);
    // ... and the diffuse stays at the body's level.
    CHECK(fit.parameters.rho_d[c] > 0.25 * 0.2);
  }
  CHECK_FALSE(fit.diagnostics.verdict.amplitude_above_one);
}

TEST_CASE("the semi-parametric profile draws an aperture-blurred peak GGX cannot, isotropic and bounded",
          "[log_ratio]") {
  CoatedPaintParameters p = paint();
  p.alpha = 0.02;
  p.aperture = degrees_to_radians(4.0);
  const CoatedPaint truth(p);
  const BrdfTable training = goniometer_table(truth, {0.0, 20.0, 60.0});
  const BrdfTable held_out = goniometer_table(truth, {40.0});
  const std::vector<PreparedSample> samples = prepared(training);
  LogRatioSettings settings;
  settings.body = BodyKind::coated;
  LogRatioModel start;
  start.rho_d = p.rho_d;
  start.body = BodyKind::coated;
  start.alpha = 0.05;
  const LogRatioFit ggx = fit_log_ratio(samples, {}, start, settings);
  REQUIRE(ggx.valid);
  const LogRatioFit profile = fit_log_ratio_profile(samples, {}, ggx.model, settings);
  REQUIRE(profile.valid);
  const FitParameters fitted = profile.model.to_parameters();
  REQUIRE(fitted.lobes.size() == 1);
  const DensityParameters& lobe = fitted.lobes[0];
  CHECK(lobe.profile == ProfileShape::mixture);
  CHECK(lobe.alpha_x == lobe.alpha_y);  // rotation invariant about the normal
  double sum = 0.0;
  for (std::size_t k = 0; k < lobe.u.weights.size(); ++k) {
    CHECK(lobe.u.weights[k] >= 0.0);
    CHECK(lobe.u.weights[k] == Approx(lobe.u.weights[lobe.u.weights.size() - 1 - k]).margin(1e-15));
    sum += lobe.u.weights[k];
  }
  CHECK(sum == Approx(1.0).margin(1e-12));
  for (int c = 0; c < 3; ++c) {
    CHECK(fitted.fresnel_r0[c] <= 1.0);
    CHECK(fitted.fresnel_r0[c] + fitted.fresnel_rise[c] <= 1.0);
  }
  const double ggx_train = log_ratio_rms(FittedBrdf(ggx.model.to_parameters()), training);
  const double profile_train = log_ratio_rms(FittedBrdf(fitted), training);
  const double ggx_held = log_ratio_rms(FittedBrdf(ggx.model.to_parameters()), held_out);
  const double profile_held = log_ratio_rms(FittedBrdf(fitted), held_out);
  INFO("training GGX " << ggx_train << " profile " << profile_train << "; held-out GGX " << ggx_held << " profile "
                       << profile_held);
  // A 4-degree aperture over a sharp coat (alpha 0.02): GGX reproduces its own rows to 0.077, the
  // profile, which follows the blurred top and the steeper fall-off, to 0.021; it also predicts
  // the incidence it did not see better (0.035 against 0.045). Every number is FittedBrdf's
  // evaluation of the returned parameters, not the fit's own loss (whose normalisers are held
  // fixed within a round).
  CHECK(profile_train < 0.5 * ggx_train);
  CHECK(profile_held < ggx_held);
  CHECK(profile_held < 0.05);
  // Another component count takes the normal equations' run-time pair count (the default 16
  // components are compiled for): the same fit, as well drawn.
  ProfileFitSettings fourteen;
  fourteen.components = 14;
  const LogRatioFit other = fit_log_ratio_profile(samples, {}, ggx.model, settings, fourteen);
  REQUIRE(other.valid);
  REQUIRE(other.model.lobes.size() == 1);
  CHECK(other.model.lobes[0].u.weights.size() == 14);
  const double other_train = log_ratio_rms(FittedBrdf(other.model.to_parameters()), training);
  INFO("14 components: training " << other_train);
  CHECK(other_train < 0.5 * ggx_train);
  CHECK(other_train < 1.5 * profile_train);
  // The default fit's log-ratio stage tries the same candidate, reports its held-out error and
  // keeps it here.
  const FitResult fit = fit_brdf(training, FitOptions{});
  INFO(fit.diagnostics.log_ratio.reason);
  CHECK(fit.diagnostics.log_ratio.taken);
  CHECK(fit.diagnostics.log_ratio.profile_holdout_log > 0.0);
  REQUIRE(fit.parameters.lobes.size() == 1);
  CHECK(fit.parameters.lobes[0].profile == ProfileShape::mixture);
  CHECK(fit.diagnostics.log_ratio.reason.find("semi-parametric profile") != std::string::npos);
  CHECK(log_ratio_rms(FittedBrdf(fit.parameters), held_out) < 0.05);
}

TEST_CASE("the verdict flags a highlight the table-wide log ratio hides, in brightness and in colour", "[log_ratio]") {
  const FittedPaint paint_fit = fitted_paint();
  const BrdfTable& table = paint_fit.table;
  const FitParameters& good = paint_fit.parameters;
  const QualityVerdict pass = judge_fit(table, good, assess_fit_quality(table, FittedBrdf(good)));
  CHECK(pass.highlight.samples >= kMinHighlightSamples);
  // 0.13: one GGX lobe with Schlick's amplitude against the coat's exact Fresnel and its
  // refracted body, 14 % too bright at the brightest samples; within the tolerance.
  CHECK(std::abs(pass.highlight.median_log_ratio) < 0.15);
  CHECK_FALSE(pass.highlight_missed);
  // The same fit with its specular amplitude halved: the peak is 2x too dim, while the
  // table-wide log ratio (mostly body samples) stays under the noise floor.
  FitParameters dim = good;
  for (int c = 0; c < 3; ++c) {
    dim.fresnel_r0[c] *= 0.5;
    dim.fresnel_rise[c] *= 0.5;
  }
  const FitQuality q = assess_fit_quality(table, FittedBrdf(dim));
  const QualityVerdict v = judge_fit(table, dim, q);
  INFO(v.line);
  CHECK_FALSE(v.misses_rows);
  CHECK(v.highlight_missed);
  CHECK(v.highlight.median_log_ratio < -0.5);
  CHECK(v.line.find("the highlight is") != std::string::npos);
  CHECK(v.line.find("too dim") != std::string::npos);

  // Its colour: the faithful fit's highlight channels agree. With the red lobe at 125 % and the
  // green and blue at 85 % the highlight is as bright on average (the brightness check passes)
  // but rendered pink, which the colour check names.
  CHECK(pass.highlight.tint() < 0.05);
  CHECK_FALSE(pass.highlight_tinted);
  CHECK(pass.line.find("colour") == std::string::npos);
  FitParameters pink = good;
  for (int c = 0; c < 3; ++c) {
    const double scale = c == 0 ? 1.25 : 0.85;
    pink.fresnel_r0[c] *= scale;
    pink.fresnel_rise[c] *= scale;
  }
  const QualityVerdict tinted = judge_fit(table, pink, assess_fit_quality(table, FittedBrdf(pink)));
  INFO(tinted.line);
  CHECK_FALSE(tinted.highlight_missed);
  CHECK(tinted.highlight_tinted);
  // ln 1.25 - ln 0.85 = 0.386 where the lobe is the whole value; the body dilutes it a little.
  CHECK(tinted.highlight.tint() > 0.3);
  CHECK(tinted.highlight.channel_median_log_ratio[1] < tinted.highlight.channel_median_log_ratio[0] - 0.3);
  CHECK(tinted.line.find("the highlight's colour is off") != std::string::npos);
  // The material's peak has one shape in every channel: the measured widths agree, and the
  // tinted line does not blame the instrument. They are measured for a tinted highlight only.
  CHECK(pass.highlight.channel_peak_width_deg[0] == 0.0);
  const Rgb& w = tinted.highlight.channel_peak_width_deg;
  CHECK(w[0] > 0.5);
  CHECK(tinted.highlight.peak_width_spread() < 0.05);
  CHECK(tinted.line.find("width about the mirror") == std::string::npos);
}

TEST_CASE("a tinted highlight whose measured channels differ in width says the instrument drew them", "[log_ratio]") {
  // The blue channel measured through a wider spot: a sharp paint's peak at alpha 0.04 in red
  // and green, at 0.06 in blue (the same energy spread wider), as a lens-imaging goniometer reads
  // each wavelength through a spot of its own. One lobe for every channel draws between them.
  CoatedPaintParameters sharp = paint();
  sharp.alpha = 0.04;
  CoatedPaintParameters wide = sharp;
  wide.alpha = 0.06;
  const CoatedPaint truth(sharp), blue_truth(wide);
  BrdfTable table = goniometer_table(truth, {0.0, 20.0, 40.0, 60.0});
  const BrdfTable blue = goniometer_table(blue_truth, {0.0, 20.0, 40.0, 60.0});
  for (std::size_t j = 0; j < table.samples.size(); ++j) table.samples[j].value[2] = blue.samples[j].value[2];
  const FitResult fit = fit_brdf(table, FitOptions{});
  REQUIRE(fit.diagnostics.status != FitStatus::failed);
  const QualityVerdict& v = fit.diagnostics.verdict;
  INFO(v.line);
  const Rgb& w = v.highlight.channel_peak_width_deg;
  CHECK(w[2] > 1.2 * w[0]);
  CHECK(w[1] == Approx(w[0]).epsilon(0.05));
  CHECK(v.highlight.peak_width_spread() > kPeakWidthSpread);
  REQUIRE(v.highlight_tinted);
  CHECK(v.line.find("width about the mirror differs by channel") != std::string::npos);
  CHECK(v.line.find("a spot of its own") != std::string::npos);
}

TEST_CASE("a body that falls where both directions graze is fitted as shadowed and predicts the grazing band",
          "[log_ratio]") {
  // The truth: one GGX lobe over a shadowed body (s = 0.6), the fall the Mini-Diff paints show at
  // theta_i = 60 deg, theta_s 61-75 deg while theta_s = 75 deg at theta_i = 0 stays flat.
  LogRatioModel truth;
  truth.alpha = 0.08;
  truth.body = BodyKind::shadowed;
  truth.grazing = 0.6;
  truth.rho_d = {0.30, 0.15, 0.05};
  truth.normal = {0.04, 0.04, 0.04};
  truth.grazing_amplitude = {1.0, 1.0, 1.0};
  const FittedBrdf brdf(truth.to_parameters());
  const BrdfTable all = goniometer_table(brdf, {0.0, 20.0, 40.0, 60.0});
  BrdfTable train = all, band = all;
  for (std::size_t i = 0; i < all.samples.size(); ++i) {
    const bool grazing = all.samples[i].theta_o > degrees_to_radians(60.0) + 1e-9;
    (grazing ? train : band).samples[i].missing = true;
  }
  band.samples.erase(std::remove_if(band.samples.begin(), band.samples.end(), [](const BrdfSample& s) { return s.missing; }),
                     band.samples.end());
  const FitResult fit = fit_brdf(train, FitOptions{});
  REQUIRE(fit.diagnostics.status != FitStatus::failed);
  CHECK(fit.parameters.body.kind == BodyKind::shadowed);
  CHECK(fit.parameters.body.grazing == Approx(0.6).margin(0.1));
  CHECK(fit.diagnostics.log_ratio.shadowed_holdout_log > 0.0);
  FitOptions lambert;
  lambert.body = BodyChoice::lambert;
  const FitResult flat = fit_brdf(train, lambert);
  const double shadowed_band = log_ratio_rms(FittedBrdf(fit.parameters), band);
  const double lambert_band = log_ratio_rms(FittedBrdf(flat.parameters), band);
  // Stated bound: the unseen grazing band within 0.03 in log ratio, a third of Lambert's miss.
  CHECK(shadowed_band < 0.03);
  CHECK(shadowed_band < lambert_band / 3.0);
}

namespace {

/// A deterministic, well-mixed Jacobian of the untied parameters (two others, a_0..2 at 2, g_0..2 at
/// 5), its residuals, and the tied Jacobian by the chain rule, column by column: d/da_c = d/da_c +
/// d/dg_c, d/db = sum_c d/dg_c (b in g_0's column, g_1 and g_2's columns zero).
struct RiseJacobian {
  static constexpr int n = 8, m = 20;
  RiseSlots slots{2, 5};
  Eigen::MatrixXd j = Eigen::MatrixXd(m, n), tied = Eigen::MatrixXd::Zero(m, n);
  Eigen::VectorXd r = Eigen::VectorXd(m);
  RiseJacobian(double frequency, double phase) {
    for (int i = 0; i < m; ++i) {
      r[i] = std::sin((frequency + 0.6) * i + phase);
      for (int k = 0; k < n; ++k) j(i, k) = std::cos(frequency * i * (k + 1) + 0.5 * phase * k);
    }
    for (int k : {0, 1}) tied.col(k) = j.col(k);
    for (int c = 0; c < 3; ++c) {
      tied.col(slots.normal + c) = j.col(slots.normal + c) + j.col(slots.grazing + c);
      tied.col(slots.grazing) += j.col(slots.grazing + c);
    }
  }
};

}  // namespace

TEST_CASE("the shared rise: the tied normal equations are those of the tied parameters", "[log_ratio]") {
  const RiseJacobian rj(0.7, 0.2);
  const RiseSlots slots = rj.slots;
  const int n = RiseJacobian::n;
  const Eigen::MatrixXd& j = rj.j;
  const Eigen::MatrixXd& tied = rj.tied;
  const Eigen::VectorXd& r = rj.r;
  Eigen::MatrixXd jtj = j.transpose() * j;
  Eigen::VectorXd jtr = j.transpose() * r;
  reduce_to_shared_rise(jtj, jtr, slots);
  CHECK((jtj - tied.transpose() * tied).cwiseAbs().maxCoeff() < 1e-12);
  CHECK((jtr - tied.transpose() * r).cwiseAbs().maxCoeff() < 1e-12);
  // The tie within the bounds: F = a_c + b in [0, 1] at every angle.
  Eigen::VectorXd x = Eigen::VectorXd::Zero(n);
  x[2] = 0.9;
  x[3] = 0.1;
  x[4] = 0.5;
  impose_shared_rise(x, 0.5, slots, true);
  CHECK(x[5] == Approx(1.0));
  CHECK(x[6] == Approx(0.2));
  CHECK(x[7] == Approx(0.6));
  CHECK(shared_rise_of(x, slots) == Approx(0.1));
  impose_shared_rise(x, -0.5, slots, true);
  CHECK(x[6] == Approx(0.0).margin(1e-15));
}

TEST_CASE("the shared rise on an active bound follows the channel that sets it", "[log_ratio]") {
  const RiseJacobian rj(0.6, 0.4);
  const RiseSlots slots = rj.slots;
  const int n = RiseJacobian::n;
  const Eigen::MatrixXd& j = rj.j;
  const Eigen::MatrixXd& tied = rj.tied;
  const Eigen::VectorXd& r = rj.r;
  // a = (0.05, 0.08, 0.03): the top bound of b is 1 - 0.08, set by channel 1.
  Eigen::VectorXd x = Eigen::VectorXd::Zero(n);
  x[2] = 0.05;
  x[3] = 0.08;
  x[4] = 0.03;
  for (const double direction : {-1.0, 1.0}) {
    // The residuals' sign chosen so that the descent pushes b up (jtr_b < 0) or down.
    const Eigen::VectorXd rr = -direction * r * ((tied.col(slots.grazing).dot(r) < 0.0) ? 1.0 : -1.0);
    for (const bool on_bound : {false, true}) {
      impose_shared_rise(x, on_bound ? 1.0 : 0.5, slots, true);  // b = 0.92 (the top) or 0.5
      Eigen::MatrixXd jtj = j.transpose() * j;
      Eigen::VectorXd jtr = j.transpose() * rr;
      const SharedRiseTie tie = tie_shared_rise(jtj, jtr, x, slots, true);
      INFO("descent " << (direction < 0 ? "up" : "down") << ", b " << tie.rise);
      CHECK(tie.hi == Approx(0.92));
      CHECK(tie.lo == Approx(-0.03));
      const bool active = on_bound && direction < 0.0;
      CHECK(tie.follows == (active ? 3 : -1));
      // On the active bound b = 1 - a_1: a_1's column is d/da_1 - d/db, b's is gone.
      Eigen::MatrixXd expect = tied;
      if (active) {
        expect.col(3) -= tied.col(slots.grazing);
        expect.col(slots.grazing).setZero();
      }
      CHECK((jtj - expect.transpose() * expect).cwiseAbs().maxCoeff() < 1e-12);
      CHECK((jtr - expect.transpose() * rr).cwiseAbs().maxCoeff() < 1e-12);
      // A step that lowers a_1 by 0.02 raises b with it on the bound: F(90 deg) stays 1 in channel 1.
      Eigen::VectorXd step = Eigen::VectorXd::Zero(n);
      step[3] = -0.02;
      step[slots.grazing] = 0.01;  // b's own step, used only when b moves on its own
      Eigen::VectorXd trial = x + step;
      impose_tied_step(trial, step, tie, slots, true);
      CHECK(shared_rise_of(trial, slots) == Approx(active ? 0.94 : tie.rise + 0.01));
      if (active) CHECK(trial[6] == Approx(1.0));
    }
  }
}

TEST_CASE("a shared rise on its bound converges as fast as a free one (a noisy Schlick plastic)", "[log_ratio]") {
  // GGX with Schlick's rise, r0 0.04 in every channel: F(90 deg) = 1, so the shared rise sits on
  // its top bound 1 - max a_c, which the noise makes one channel's. Held there while a_c moved,
  // b was clamped back after every step and the profile fit crawled through its iteration cap.
  GgxParameters p;
  p.alpha_x = p.alpha_y = 0.12;
  p.r0 = {0.04, 0.04, 0.04};
  p.rho_d = {0.45, 0.12, 0.08};
  const AnisotropicGgx truth(p);
  BrdfTable table = goniometer_table(truth, {0.0, 20.0, 40.0, 60.0});
  for (std::size_t i = 0; i < table.samples.size(); ++i) {
    for (int c = 0; c < 3; ++c) table.samples[i].value[c] *= 1.0 + 0.02 * std::sin(1.7 * i + 2.1 * c);
  }
  const std::vector<PreparedSample> samples = prepared(table);
  LogRatioModel start;
  start.rho_d = p.rho_d;
  start.alpha = 0.12;
  start.normal = {0.05, 0.05, 0.05};
  start.grazing_amplitude = {0.9, 0.9, 0.9};
  LogRatioSettings free_rise;
  LogRatioSettings shared = free_rise;
  shared.shared_rise = true;
  const LogRatioFit ggx_free = fit_log_ratio(samples, {}, start, free_rise);
  const LogRatioFit ggx_shared = fit_log_ratio(samples, {}, start, shared);
  REQUIRE(ggx_free.valid);
  REQUIRE(ggx_shared.valid);
  const LogRatioFit free_fit = fit_log_ratio_profile(samples, {}, ggx_free.model, free_rise);
  const LogRatioFit shared_fit = fit_log_ratio_profile(samples, {}, ggx_shared.model, shared);
  REQUIRE(shared_fit.valid);
  INFO("GGX iterations: free " << ggx_free.iterations << ", shared " << ggx_shared.iterations
                               << "; profile: free " << free_fit.iterations << " (loss " << free_fit.loss
                               << "), shared " << shared_fit.iterations << " (loss " << shared_fit.loss << ")");
  const LogRatioModel& m = shared_fit.model;
  double a_max = 0.0;
  for (int c = 0; c < 3; ++c) a_max = std::max(a_max, m.normal[c]);
  for (int c = 0; c < 3; ++c) CHECK(m.grazing_amplitude[c] - m.normal[c] == Approx(1.0 - a_max).margin(1e-12));
  CHECK(shared_fit.converged);
  CHECK(shared_fit.iterations <= 2 * free_fit.iterations + 3);
  CHECK(ggx_shared.iterations <= 2 * ggx_free.iterations + 3);
  // One rise for the three channels costs almost nothing where the truth has one.
  CHECK(shared_fit.loss < free_fit.loss * 1.002);
}

TEST_CASE("a rise the table barely sees is one for every channel: per-wavelength peaks at 60 deg do not colour the rim",
          "[log_ratio]") {
  // The coat's Fresnel is the same at every wavelength; at theta_i = 60 the instrument reads the
  // peak 30 % low in red and 60 % high in blue (the per-wavelength structure of real scans at
  // their last incidence). A rise per channel follows it and colours F(90 deg); the shared one
  // cannot.
  const CoatedPaint truth(paint());
  BrdfTable train = goniometer_table(truth, {0.0, 20.0, 40.0, 60.0});
  for (BrdfSample& s : train.samples) {
    const Vec3 k1 = direction_from_spherical(s.theta_i, s.phi_i), k2 = direction_from_spherical(s.theta_o, s.phi_o);
    const bool peak = half_vector(k1, k2).z > std::cos(degrees_to_radians(25.0));  // theta_h < 25 deg
    if (std::abs(radians_to_degrees(s.theta_i) - 60.0) < 1e-6 && peak) {
      s.value[0] *= 0.7;
      s.value[2] *= 1.5;
    }
  }
  const BrdfTable held = goniometer_table(truth, {50.0});
  FitOptions per_channel;
  per_channel.rise = RiseChannels::per_channel;
  const FitResult shared_fit = fit_brdf(train, FitOptions{});
  const FitResult free_fit = fit_brdf(train, per_channel);
  REQUIRE(shared_fit.diagnostics.log_ratio.taken);
  REQUIRE(free_fit.diagnostics.log_ratio.taken);
  auto grazing_spread = [](const FitParameters& p) {
    double lo = 1e300, hi = -1e300;
    for (int c = 0; c < 3; ++c) {
      lo = std::min(lo, p.fresnel_r0[c] + p.fresnel_rise[c]);
      hi = std::max(hi, p.fresnel_r0[c] + p.fresnel_rise[c]);
    }
    return hi - lo;
  };
  const FitParameters& p = shared_fit.parameters;
  for (int c = 1; c < 3; ++c) CHECK(p.fresnel_rise[c] == Approx(p.fresnel_rise[0]).margin(1e-12));
  INFO("F(90) spread: shared " << grazing_spread(p) << ", per channel " << grazing_spread(free_fit.parameters));
  CHECK(grazing_spread(free_fit.parameters) > 0.2);
  CHECK(grazing_spread(p) < 0.05);
  // It predicts an incidence it never saw as well as the per-channel rise does.
  const double shared_log = log_ratio_rms(FittedBrdf(p), held);
  const double free_log = log_ratio_rms(FittedBrdf(free_fit.parameters), held);
  INFO("held-out log: shared " << shared_log << ", per channel " << free_log);
  CHECK(shared_log < 1.05 * free_log + 0.005);
}

TEST_CASE("one amplitude for every channel: the tied normal equations are those of the tied parameters",
          "[log_ratio]") {
  const RiseJacobian rj(0.45, 0.9);
  const RiseSlots slots = rj.slots;
  const Eigen::MatrixXd& j = rj.j;
  const Eigen::VectorXd& r = rj.r;
  // Tied parameters: a_0 for every a_c, g_0 for every g_c; the other four slots are none.
  Eigen::MatrixXd tied = Eigen::MatrixXd::Zero(RiseJacobian::m, RiseJacobian::n);
  for (int k : {0, 1}) tied.col(k) = j.col(k);
  for (int c = 0; c < 3; ++c) {
    tied.col(slots.normal) += j.col(slots.normal + c);
    tied.col(slots.grazing) += j.col(slots.grazing + c);
  }
  Eigen::MatrixXd jtj = j.transpose() * j;
  Eigen::VectorXd jtr = j.transpose() * r;
  reduce_to_neutral_amplitude(jtj, jtr, slots);
  CHECK((jtj - tied.transpose() * tied).cwiseAbs().maxCoeff() < 1e-12);
  CHECK((jtr - tied.transpose() * r).cwiseAbs().maxCoeff() < 1e-12);
  Eigen::VectorXd x = Eigen::VectorXd::Zero(RiseJacobian::n);
  x[2] = 0.03;
  x[3] = 0.06;
  x[4] = 0.09;
  x[5] = 0.5;
  x[6] = 0.8;
  x[7] = 1.1;
  start_neutral_amplitude(x, slots);
  for (int c = 0; c < 3; ++c) {
    CHECK(x[slots.normal + c] == Approx(0.06));
    CHECK(x[slots.grazing + c] == Approx(0.8));
  }
  x[2] = 0.1;
  x[5] = 0.7;
  impose_neutral_amplitude(x, slots);
  CHECK(x[4] == 0.1);
  CHECK(x[7] == 0.7);
}

TEST_CASE("rise auto: a dielectric's highlight is one for every channel, a metal's keeps its colour", "[log_ratio]") {
  auto noisy = [](BrdfTable table) {
    for (std::size_t i = 0; i < table.samples.size(); ++i) {
      for (int c = 0; c < 3; ++c) table.samples[i].value[c] *= 1.0 + 0.03 * std::sin(1.3 * i + 2.7 * c);
    }
    return table;
  };
  // A coated paint: a coloured body under a clear coat whose Fresnel is one for every channel.
  const CoatedPaint paint_truth(paint());
  const BrdfTable painted = noisy(goniometer_table(paint_truth, {0.0, 20.0, 40.0, 60.0}));
  const FitResult dielectric = fit_brdf(painted, FitOptions{});
  const LogRatioStageReport& d = dielectric.diagnostics.log_ratio;
  REQUIRE(d.taken);
  INFO("paint: screening log one amplitude " << d.neutral_screen_log << ", F(0) per channel " << d.coloured_screen_log);
  CHECK(d.neutral_screen_log > 0.0);
  CHECK(d.neutral_amplitude);
  const FitParameters& p = dielectric.parameters;
  for (int c = 1; c < 3; ++c) {
    CHECK(p.fresnel_r0[c] == p.fresnel_r0[0]);
    CHECK(p.fresnel_rise[c] == p.fresnel_rise[0]);
  }
  CHECK(d.reason.find("amplitude one for every channel") != std::string::npos);
  CHECK(dielectric.diagnostics.amplitude_reason.find("one for every channel") != std::string::npos);
  // A gold-like conductor: F(0) differs by a factor of two between the channels, no body.
  GgxParameters gold;
  gold.alpha_x = gold.alpha_y = 0.15;
  gold.r0 = {0.95, 0.70, 0.35};
  gold.rho_d = {0.0, 0.0, 0.0};
  const AnisotropicGgx metal_truth(gold);
  const BrdfTable metal_table = noisy(goniometer_table(metal_truth, {0.0, 20.0, 40.0, 60.0}));
  const FitResult metal = fit_brdf(metal_table, FitOptions{});
  const LogRatioStageReport& m = metal.diagnostics.log_ratio;
  INFO("metal: screening log one amplitude " << m.neutral_screen_log << ", F(0) per channel " << m.coloured_screen_log
                                             << "; " << m.reason);
  REQUIRE(m.neutral_screen_log > 0.0);
  CHECK(!m.neutral_amplitude);
  CHECK(m.coloured_screen_log < 0.5 * m.neutral_screen_log);
  CHECK(metal.parameters.fresnel_r0[0] > 1.5 * metal.parameters.fresnel_r0[2]);
  CHECK(metal.diagnostics.amplitude_reason.find("one for every channel") == std::string::npos);
}

TEST_CASE("the body that predicts the held-out rows best is kept (no margin for Lambert's)",
          "[log_ratio]") {
  // Truths whose bodies fall towards grazing a little and much (s from 0.03 to 0.3): on each the
  // stage fits Lambert's, the coated and the shadowed body on the same rows, and keeps the one
  // with the lowest held-out log RMS (Lambert's on a tie: it is tried first). A fall of a few
  // per cent shows in the held-out rows only a little, so a margin for Lambert's body would keep
  // it on the weak falls here.
  int shadowed_kept = 0;
  for (double s : {0.03, 0.06, 0.1, 0.3}) {
    CAPTURE(s);
    LogRatioModel truth;
    truth.alpha = 0.08;
    truth.body = BodyKind::shadowed;
    truth.grazing = s;
    truth.rho_d = {0.30, 0.15, 0.05};
    truth.normal = {0.04, 0.04, 0.04};
    truth.grazing_amplitude = {1.0, 1.0, 1.0};
    BrdfTable table = goniometer_table(FittedBrdf(truth.to_parameters()), {0.0, 20.0, 40.0, 60.0});
    // 2 % multiplicative noise, deterministic, so that no body reproduces the rows to rounding.
    for (std::size_t i = 0; i < table.samples.size(); ++i) {
      const double wobble = 0.02 * std::sin(12.9898 * static_cast<double>(i) + 78.233);
      for (double& v : table.samples[i].value) v *= 1.0 + wobble;
    }
    const FitResult fit = fit_brdf(table, FitOptions{});
    REQUIRE(fit.diagnostics.status != FitStatus::failed);
    const LogRatioStageReport& r = fit.diagnostics.log_ratio;
    REQUIRE(r.lambert_holdout_log > 0.0);
    REQUIRE(r.shadowed_holdout_log > 0.0);
    CAPTURE(r.lambert_holdout_log, r.coated_holdout_log, r.shadowed_holdout_log);
    BodyKind best = BodyKind::lambert;
    double best_log = r.lambert_holdout_log;
    if (r.coated_holdout_log > 0.0 && r.coated_holdout_log < best_log) {
      best = BodyKind::coated;
      best_log = r.coated_holdout_log;
    }
    if (r.shadowed_holdout_log < best_log) best = BodyKind::shadowed;
    CHECK(r.body == best);
    if (r.body == BodyKind::shadowed) ++shadowed_kept;
  }
  // Every truth here is shadowed; at s = 0.03 its body predicts the held-out rows 1.3 % better
  // than Lambert's (0.01379 against 0.01397).
  CHECK(shadowed_kept == 4);
}
