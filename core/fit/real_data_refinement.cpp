// The robust log-ratio stage and its held-out decision (real_data_refinement.h).
#include "fit/real_data_refinement.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

#include "fit/log_ratio_profile.h"
#include "fit/sample_values.h"
#include "math/errors.h"
#include "model/fitted_brdf.h"

namespace brdfmap {

namespace {

/// 15-degree cells of theta, 0-15 ... 75-90.
constexpr int kCells = 6;
constexpr double kCellDegrees = 15.0;
/// An isotropic candidate replaces an anisotropic current model outside the bounds on a table of
/// several phi_i (where the ellipse is measured) when its held-out error is at most this multiple
/// of the current model's.
constexpr double kInadmissibleTolerance = 1.5;
/// An isotropic candidate replaces an anisotropic current model on a one-phi_i table when its
/// held-out error is at most this multiple of the current model's (an anisotropic material
/// measured in one plane of incidence predicts its rows clearly better than any circle: the
/// suite's noisy fabric came within 1.5x, and an isotropic fit was 18x worse at other incidences).
constexpr double kIsotropyTolerance = 1.1;
// F above 1 by at most this much is noise around a lobe whose F reaches 1 at grazing (the fit's
// physical-bound note allows the same margin, fit_completion.cpp): such a model gives way to the
// bounded candidate within kInadmissibleTolerance, not always (a noisy GGX goniometer table fitted
// to a held-out log RMS of 0.049 with F = 1.03 was replaced by a candidate at 0.160).
constexpr double kSlightExcess = 0.05;
/// The screening's candidate must come within this multiple of the current model's held-out
/// error (on the screening rows) to be fitted in full.
constexpr double kScreenTolerance = 1.25;

int cell_of(double theta) {
  return std::clamp(static_cast<int>(std::floor(radians_to_degrees(theta) / kCellDegrees + 1e-9)), 0, kCells - 1);
}

/// RMS of the log ratio of `model` over the samples `rows`, all channels.
double holdout_log(const std::vector<PreparedSample>& samples, const std::vector<std::size_t>& rows,
                   const FittedBrdf& model, double epsilon, const ResponseSamples* response = nullptr) {
  double sum = 0.0;
  std::size_t n = 0;
  for (std::size_t j : rows) {
    const Rgb f = response_value(model, samples, response, j);
    for (int c = 0; c < 3; ++c) {
      const double r = log_ratio(f[c], samples[j].value[c], epsilon);
      sum += r * r;
      ++n;
    }
  }
  return n > 0 ? std::sqrt(sum / static_cast<double>(n)) : 0.0;
}

/// holdout_log of a model from its values at the samples (sample_values.h: FittedBrdf's, as
/// response_value reads it without a response): the same numbers.
double holdout_log(const std::vector<PreparedSample>& samples, const std::vector<std::size_t>& rows,
                   const std::vector<Rgb>& model_values, double epsilon) {
  double sum = 0.0;
  std::size_t n = 0;
  for (std::size_t j : rows) {
    const Rgb& f = model_values[j];
    for (int c = 0; c < 3; ++c) {
      const double r = log_ratio(f[c], samples[j].value[c], epsilon);
      sum += r * r;
      ++n;
    }
  }
  return n > 0 ? std::sqrt(sum / static_cast<double>(n)) : 0.0;
}

/// holdout_log of `model` over `rows` of turned_samples(samples, response), each row's
/// directions turned into the sample's frame here (the same numbers, without turning and
/// copying the rows not read).
double turned_holdout_log(const std::vector<PreparedSample>& samples, const std::vector<std::size_t>& rows,
                          const MeasuredResponse& response, const FittedBrdf& model, double epsilon) {
  double sum = 0.0;
  std::size_t n = 0;
  const bool tilted = response.tilted();
  for (std::size_t j : rows) {
    const PreparedSample& s = samples[j];
    const Vec3 k1 = tilted ? to_sample_frame(response, s.k1) : s.k1;
    const Vec3 k2 = tilted ? to_sample_frame(response, s.k2) : s.k2;
    const Rgb f = model.evaluate(k1, k2).value_or(Rgb{0.0, 0.0, 0.0});
    for (int c = 0; c < 3; ++c) {
      const double r = log_ratio(f[c], s.value[c], epsilon);
      sum += r * r;
      ++n;
    }
  }
  return n > 0 ? std::sqrt(sum / static_cast<double>(n)) : 0.0;
}

/// `rows` thinned evenly to at most `count`.
std::vector<std::size_t> thin_to(const std::vector<std::size_t>& rows, std::size_t count) {
  if (rows.size() <= count) return rows;
  std::vector<std::size_t> out;
  const double step = static_cast<double>(rows.size()) / static_cast<double>(count);
  for (double k = 0.0; static_cast<std::size_t>(k) < rows.size(); k += step) out.push_back(rows[static_cast<std::size_t>(k)]);
  return out;
}

/// Whether the lobes of `model` are rotation invariant about the normal.
bool rotation_invariant(const FitParameters& model) {
  for (const DensityParameters& lobe : model.lobes) {
    if (lobe.form != DensityForm::elliptical || lobe.alpha_x != lobe.alpha_y) return false;
  }
  return true;
}

/// Which physical bound `model` breaks ("F exceeds 1", "rho_d is under the floor"), or null.
const char* outside_bounds(const FitParameters& model, const Rgb& rho_d_floor) {
  for (int c = 0; c < 3; ++c) {
    // F = a + b (1 - c)^n runs between a and a + b; 1e-9: rounding of a bounded fit.
    if (std::max(model.fresnel_r0[c], model.fresnel_r0[c] + model.fresnel_rise[c]) > 1.0 + 1e-9) return "F exceeds 1";
  }
  for (int c = 0; c < 3; ++c) {
    if (model.rho_d[c] < rho_d_floor[c]) return "rho_d is under the floor";
  }
  return nullptr;
}

/// True when the model's only bound broken is F above 1 by at most kSlightExcess.
bool only_slightly_above_one(const FitParameters& model, const Rgb& rho_d_floor) {
  for (int c = 0; c < 3; ++c) {
    if (model.rho_d[c] < rho_d_floor[c]) return false;
    if (std::max(model.fresnel_r0[c], model.fresnel_r0[c] + model.fresnel_rise[c]) > 1.0 + kSlightExcess) return false;
  }
  return true;
}

/// The best of a few starts of the log-ratio fit (roughness from the current lobe when it is
/// GGX, and a sharp and a broad one).
LogRatioFit best_fit(const std::vector<PreparedSample>& samples, const std::vector<std::size_t>& use,
                     const FitParameters& current, const LogRatioSettings& settings) {
  std::vector<double> starts = {0.05, 0.2};
  if (current.lobes.size() == 1 && is_ggx_profile(current.lobes[0])) {
    const DensityParameters& lobe = current.lobes[0];
    starts.insert(starts.begin(), std::sqrt(lobe.alpha_x * lobe.alpha_y / lobe.profile_beta));
  }
  LogRatioFit best;
  for (double alpha : starts) {
    LogRatioModel start;
    start.body = settings.body;
    start.alpha = alpha;
    start.grazing = settings.body != BodyKind::lambert ? 0.5 : 0.0;
    for (int c = 0; c < 3; ++c) {
      start.rho_d[c] = std::max(current.rho_d[c], settings.rho_d_floor[c]);
      start.normal[c] = 0.04;
      start.grazing_amplitude[c] = 0.5;
    }
    const LogRatioFit fit = fit_log_ratio(samples, use, start, settings);
    if (fit.valid && (!best.valid || fit.loss < best.loss)) best = fit;
  }
  return best;
}

}  // namespace

namespace {

/// find_down_weighted from the model's value at each sample, `value_at(j)`.
template <typename ValueAt>
DownWeightedSamples down_weighted_of(const std::vector<PreparedSample>& samples, const RealDataStageSettings& settings,
                                     ValueAt&& value_at) {
  DownWeightedSamples out;
  std::vector<std::size_t> cells(kCells * kCells, 0);
  for (std::size_t j = 0; j < samples.size(); ++j) {
    const PreparedSample& s = samples[j];
    const Rgb f = value_at(j);
    for (int c = 0; c < 3; ++c) {
      ++out.compared;
      const double r = log_ratio(f[c], s.value[c], settings.epsilon);
      if (robust_weight(settings.loss, r, settings.delta) >= kDownWeighted) continue;
      ++out.values;
      ++out.per_channel[c];
      ++cells[cell_of(s.theta_i) * kCells + cell_of(s.theta_o)];
    }
  }
  // |r| where the weight crosses kDownWeighted (robust_loss.h).
  switch (settings.loss) {
    case RobustLoss::soft_l1: out.threshold = std::sqrt(3.0) * settings.delta; break;
    case RobustLoss::huber: out.threshold = 2.0 * settings.delta; break;
    case RobustLoss::cauchy: out.threshold = settings.delta; break;
    case RobustLoss::squared: out.threshold = 0.0; break;
  }
  if (out.values == 0) return out;
  const auto worst = std::max_element(cells.begin(), cells.end()) - cells.begin();
  out.in_region = cells[worst];
  out.theta_i_min_deg = kCellDegrees * static_cast<double>(worst / kCells);
  out.theta_i_max_deg = out.theta_i_min_deg + kCellDegrees;
  out.theta_o_min_deg = kCellDegrees * static_cast<double>(worst % kCells);
  out.theta_o_max_deg = out.theta_o_min_deg + kCellDegrees;
  return out;
}

}  // namespace

DownWeightedSamples find_down_weighted(const std::vector<PreparedSample>& samples, const FitParameters& model,
                                       const RealDataStageSettings& settings, const ResponseSamples* response) {
  const FittedBrdf brdf(model);
  // As the fit read it: through the spot where the response spreads the sample.
  return down_weighted_of(samples, settings, [&](std::size_t j) { return response_value(brdf, samples, response, j); });
}

DownWeightedSamples find_down_weighted(const std::vector<PreparedSample>& samples, const std::vector<Rgb>& model_values,
                                       const RealDataStageSettings& settings) {
  return down_weighted_of(samples, settings, [&](std::size_t j) { return model_values[j]; });
}

namespace {

/// One candidate per admissible body, from the screening's roughness; the simpler (lambert)
/// unless the better of the one-parameter bodies (coated, shadowed) predicts the held-out rows
/// more than 2 % better. Records the bodies' held-out errors and the chosen one in `decision`.
LogRatioFit fit_bodies(const std::vector<PreparedSample>& samples, const std::vector<std::size_t>& train,
                       const std::vector<std::size_t>& held, const LogRatioModel& screened,
                       const RealDataStageSettings& settings, LogRatioSettings& fit_settings,
                       LogRatioStageReport& decision) {
  const auto admissible = [&](BodyKind body) {
    switch (settings.body) {
      case BodyChoice::automatic: return true;
      case BodyChoice::lambert: return body == BodyKind::lambert;
      case BodyChoice::coated: return body == BodyKind::coated;
      case BodyChoice::shadowed: return body == BodyKind::shadowed;
    }
    return false;
  };
  LogRatioFit chosen;
  for (BodyKind body : {BodyKind::lambert, BodyKind::coated, BodyKind::shadowed}) {
    if (!admissible(body)) continue;
    fit_settings.body = body;
    LogRatioModel start = screened;
    start.body = body;
    start.grazing = body != BodyKind::lambert ? 0.5 : 0.0;
    const LogRatioFit fit = fit_log_ratio(samples, train, start, fit_settings);
    if (!fit.valid) continue;
    const double log = holdout_log(samples, held, FittedBrdf(fit.model.to_parameters()), settings.epsilon);
    (body == BodyKind::lambert   ? decision.lambert_holdout_log
     : body == BodyKind::coated ? decision.coated_holdout_log
                                : decision.shadowed_holdout_log) = log;
    // The body that predicts the held-out rows best; Lambert's on a tie (it is tried first).
    // Why no margin for Lambert's: the held-out rows are every 5th sample of the same angles,
    // so the grazing fall-off a one-parameter body adds shows there only a little, while the
    // rows it decides (an unseen elevation band, an unseen incidence) lie where that fall-off
    // is largest. A 2 % margin kept Lambert's body on paints whose backward body at
    // theta_i 60, theta_o >= 60 deg is 20 % below it (bench/ANALYSIS.md).
    if (!chosen.valid || log < decision.candidate_holdout_log) {
      chosen = fit;
      decision.candidate_holdout_log = log;
      decision.body = body;
    }
  }
  return chosen;
}

/// A candidate after the body's (`fit`, its held-out log RMS `log`) replaces `chosen` when it
/// predicts the held-out rows more than 2 % better; says so in `why`.
bool replaces_chosen(const LogRatioFit& fit, double log, const char* what, LogRatioFit& chosen,
                     LogRatioStageReport& decision, std::ostringstream& why) {
  if (!(log < 0.98 * decision.candidate_holdout_log)) return false;
  why << what << " (held-out log RMS " << log << ", against " << decision.candidate_holdout_log << "); ";
  chosen = fit;
  decision.candidate_holdout_log = log;
  return true;
}

/// The pipeline's own lobe shape (its profile: Student-t or the semi-parametric mixture) with
/// the body and a bounded amplitude refitted: it keeps a peak shape one GGX lobe cannot draw.
/// Replaces `chosen` when it predicts the held-out rows more than 2 % better; only an isotropic
/// pipeline lobe (the stage's model is rotation invariant about the normal). Returns whether it
/// did; `pipeline_lobe` then holds the lobe's values at the samples.
bool refit_pipeline_lobe(const std::vector<PreparedSample>& samples, const std::vector<std::size_t>& train,
                         const std::vector<std::size_t>& held, const std::vector<std::size_t>& refit_rows,
                         const FitParameters& current, const RealDataStageSettings& settings,
                         const LogRatioSettings& fit_settings, LogRatioFit& chosen, LogRatioStageReport& decision,
                         std::vector<double>& pipeline_lobe, std::ostringstream& why) {
  const bool circular = current.lobes.size() == 1 && current.lobes[0].form == DensityForm::elliptical &&
                        current.lobes[0].alpha_x == current.lobes[0].alpha_y;
  if (!chosen.valid || !circular) return false;
  FitParameters unit = current;
  unit.rho_d = {0.0, 0.0, 0.0};
  unit.body = BodyReflection{};
  unit.fresnel_r0 = {1.0, 1.0, 1.0};
  unit.fresnel_rise = {0.0, 0.0, 0.0};
  const FittedBrdf shape(unit);
  // Only at the rows a fit reads (the training rows, and those of the final refit when the
  // candidate is kept): the others stay NaN.
  pipeline_lobe.assign(samples.size(), std::numeric_limits<double>::quiet_NaN());
  for (const std::vector<std::size_t>* rows : {&train, &refit_rows}) {
    for (std::size_t j : *rows) pipeline_lobe[j] = response_specular(shape, samples, fit_settings.response, j)[0];
  }
  LogRatioSettings kept = fit_settings;
  kept.body = decision.body;
  kept.fixed_lobe = &pipeline_lobe;
  LogRatioModel start = chosen.model;
  start.lobes = current.lobes;
  const LogRatioFit fit = fit_log_ratio(samples, train, start, kept);
  if (!fit.valid) return false;
  const double log =
      holdout_log(samples, held, FittedBrdf(fit.model.to_parameters()), settings.epsilon, fit_settings.response);
  return replaces_chosen(fit, log, "the pipeline's lobe with a refitted body and amplitude", chosen, decision, why);
}

/// The lens's radial distortion (model/measured_response.h to_true_direction): the chosen GGX
/// candidate refitted on the screening's thinned rows with the recorded directions corrected by
/// each trial kappa of `settings.distortions`; the best (moved to the vertex of the parabola
/// through it and its two neighbours when they bracket it) refitted on every training row and
/// kept when it predicts the held-out rows more than `settings.distortion_margin` better.
/// `decision.response` then holds it. Only where a lens images the hemisphere (the projected
/// disk is among the spot's charts): a goniometer reads its angles from its arms.
bool choose_distortion(const std::vector<PreparedSample>& recorded, const std::vector<PreparedSample>& samples,
                       const std::vector<std::size_t>& train,
                       const std::vector<std::size_t>& held, const RealDataStageSettings& settings,
                       const LogRatioSettings& fit_settings, LogRatioFit& chosen, LogRatioStageReport& decision,
                       std::ostringstream& why) {
  const bool lens = std::find(settings.spot_charts.begin(), settings.spot_charts.end(), SpotChart::disk) !=
                    settings.spot_charts.end();
  if (!chosen.valid || settings.distortions.empty() || !(lens || settings.any_lens)) return false;
  LogRatioSettings lens_settings = fit_settings;
  lens_settings.body = decision.body;
  lens_settings.fixed_lobe = nullptr;
  const std::vector<std::size_t> trial_train = thin_to(train, settings.screen_samples);
  const std::vector<std::size_t> trial_held = thin_to(held, settings.screen_samples);
  // The trials' reference: the candidate as it reads the directions now (undistorted, or
  // through the calibrated lens), refitted on the same thinned rows (the chosen candidate,
  // fitted on every training row, would favour itself).
  const LogRatioFit plain = fit_log_ratio(samples, trial_train, chosen.model, lens_settings);
  if (!plain.valid) return false;
  const double undistorted = holdout_log(samples, trial_held, FittedBrdf(plain.model.to_parameters()), settings.epsilon);
  decision.distortion_trials.push_back({decision.response.distortion, undistorted});
  std::size_t best = settings.distortions.size();
  double best_log = undistorted;
  std::vector<double> logs(settings.distortions.size(), std::numeric_limits<double>::infinity());
  for (std::size_t t = 0; t < settings.distortions.size(); ++t) {
    MeasuredResponse response = decision.response;
    if (settings.distortions[t] == response.distortion) {
      logs[t] = undistorted;
      continue;
    }
    response.distortion = settings.distortions[t];
    const std::vector<PreparedSample> corrected = corrected_samples(recorded, response);
    const LogRatioFit fit = fit_log_ratio(corrected, trial_train, chosen.model, lens_settings);
    if (!fit.valid) continue;
    const double log = holdout_log(corrected, trial_held, FittedBrdf(fit.model.to_parameters()), settings.epsilon);
    logs[t] = log;
    decision.distortion_trials.push_back({settings.distortions[t], log});
    if (log < best_log) {
      best_log = log;
      best = t;
    }
  }
  if (best == settings.distortions.size() || !(best_log < (1.0 - settings.distortion_margin) * undistorted)) return false;
  double kappa = settings.distortions[best];
  if (best > 0 && best + 1 < settings.distortions.size()) {
    // The vertex of the parabola through the best trial and its neighbours (equally spaced).
    const double lo = logs[best - 1], hi = logs[best + 1];
    const double curvature = lo - 2.0 * best_log + hi;
    const double step = settings.distortions[best + 1] - settings.distortions[best];
    if (std::isfinite(lo) && std::isfinite(hi) && curvature > 0.0) {
      kappa += std::clamp(0.5 * (lo - hi) / curvature, -0.5, 0.5) * step;
    }
  }
  MeasuredResponse response = decision.response;
  response.distortion = kappa;
  const std::vector<PreparedSample> corrected = corrected_samples(recorded, response);
  const LogRatioFit fit = fit_log_ratio(corrected, train, chosen.model, lens_settings);
  if (!fit.valid) return false;
  const double log = holdout_log(corrected, held, FittedBrdf(fit.model.to_parameters()), settings.epsilon);
  decision.distortion_holdout_log = log;
  if (!(log < (1.0 - settings.distortion_margin) * decision.candidate_holdout_log)) return false;
  why << "the lens's radial distortion kappa " << kappa << " (held-out log RMS " << log << ", against "
      << decision.candidate_holdout_log << " at kappa " << decision.response.distortion << "); ";
  chosen = fit;
  decision.candidate_holdout_log = log;
  decision.response = response;
  return true;
}

/// The sample's tilt (model/measured_response.h): the chosen GGX candidate refitted with the
/// sample normal's x and y free, first on the screening's thinned rows and, when that predicts
/// its held-out rows more than `settings.tilt_margin` better, on every training row. Kept when it
/// predicts the held-out rows (in the tilted frame) more than `settings.tilt_margin` better;
/// `decision.response` then holds it.
bool choose_tilt(const std::vector<PreparedSample>& samples, const std::vector<std::size_t>& train,
                 const std::vector<std::size_t>& held, const RealDataStageSettings& settings,
                 const LogRatioSettings& fit_settings, LogRatioFit& chosen, LogRatioStageReport& decision,
                 std::ostringstream& why) {
  if (!chosen.valid || !settings.fit_tilt) return false;
  LogRatioSettings tilted = fit_settings;
  tilted.body = decision.body;
  tilted.fixed_lobe = nullptr;
  tilted.fit_tilt = true;
  // First on the screening's thinned rows: most tables have no tilt worth keeping, and the
  // full fit (four evaluations of the lobe per sample and step) is then not paid for.
  const std::vector<std::size_t> trial_train = thin_to(train, settings.screen_samples);
  const std::vector<std::size_t> trial_held = thin_to(held, settings.screen_samples);
  LogRatioFit screen = fit_log_ratio(samples, trial_train, chosen.model, tilted);
  if (!screen.valid || (screen.model.tilt_x == 0.0 && screen.model.tilt_y == 0.0)) return false;
  MeasuredResponse screened;
  screened.tilt_x = screen.model.tilt_x;
  screened.tilt_y = screen.model.tilt_y;
  screen.model.tilt_x = screen.model.tilt_y = 0.0;
  const double screen_log = turned_holdout_log(samples, trial_held, screened,
                                               FittedBrdf(screen.model.to_parameters()), settings.epsilon);
  const double untilted = holdout_log(samples, trial_held, FittedBrdf(chosen.model.to_parameters()), settings.epsilon);
  if (!(screen_log < (1.0 - settings.tilt_margin) * untilted)) return false;
  LogRatioModel start = chosen.model;
  start.tilt_x = screened.tilt_x;
  start.tilt_y = screened.tilt_y;
  LogRatioFit fit = fit_log_ratio(samples, train, start, tilted);
  if (!fit.valid || (fit.model.tilt_x == 0.0 && fit.model.tilt_y == 0.0)) return false;
  MeasuredResponse tilt = decision.response;  // a lens distortion kept before it stays
  tilt.tilt_x = fit.model.tilt_x;
  tilt.tilt_y = fit.model.tilt_y;
  fit.model.tilt_x = fit.model.tilt_y = 0.0;  // the material, in the sample's frame
  const double log = turned_holdout_log(samples, held, tilt, FittedBrdf(fit.model.to_parameters()), settings.epsilon);
  decision.tilt_holdout_log = log;
  if (!(log < (1.0 - settings.tilt_margin) * decision.candidate_holdout_log)) return false;
  why << "the sample tilted by (" << tilt.tilt_x << ", " << tilt.tilt_y << ") (held-out log RMS " << log
      << ", against " << decision.candidate_holdout_log << " untilted); ";
  chosen = fit;
  decision.candidate_holdout_log = log;
  decision.response = tilt;
  return true;
}

/// The instrument's response (model/measured_response.h). The chosen GGX candidate is refitted
/// through each trial spot size of `settings.disk_sigmas` on the screening's thinned rows (a
/// tenth of the cost of a full fit each); the best size is then fitted on every training row and
/// replaces `chosen` when it predicts the held-out rows (as the instrument reads them) more than
/// `settings.response_margin` better than the unblurred candidate. Returns whether it did;
/// `store` then holds the samples read through it (the later candidates and the final fit use
/// them).
bool choose_response(const std::vector<PreparedSample>& instrument, const std::vector<PreparedSample>& samples,
                     const std::vector<std::size_t>& train, const std::vector<std::size_t>& held,
                     const RealDataStageSettings& settings, const LogRatioSettings& fit_settings, LogRatioFit& chosen,
                     LogRatioStageReport& decision, ResponseSamples& store, std::ostringstream& why) {
  if (!chosen.valid || settings.disk_sigmas.empty() || settings.spot_charts.empty()) return false;
  const FittedBrdf reference(chosen.model.to_parameters());
  LogRatioSettings blurred = fit_settings;
  blurred.body = decision.body;
  blurred.fixed_lobe = nullptr;
  const std::vector<std::size_t> trial_train = thin_to(train, settings.screen_samples);
  const std::vector<std::size_t> trial_held = thin_to(held, settings.screen_samples);
  std::vector<std::size_t> trial_rows = trial_train;
  trial_rows.insert(trial_rows.end(), trial_held.begin(), trial_held.end());
  const double unblurred = holdout_log(samples, trial_held, reference, settings.epsilon);
  double best_log = unblurred, best_sigma = 0.0;
  SpotChart best_chart = SpotChart::disk;
  for (SpotChart chart : settings.spot_charts) {
    for (double sigma : settings.disk_sigmas) {
      MeasuredResponse response = decision.response;
      response.disk_sigma = sigma;
      response.chart = chart;
      const ResponseSamples read = response_samples(instrument, response, reference, settings.epsilon, &trial_rows);
      blurred.response = &read;
      const LogRatioFit fit = fit_log_ratio(samples, trial_train, chosen.model, blurred);
      if (!fit.valid) continue;
      const double log =
          holdout_log(samples, trial_held, FittedBrdf(fit.model.to_parameters()), settings.epsilon, &read);
      decision.response_trials.push_back({sigma, log, chart});
      if (log < best_log) {
        best_log = log;
        best_sigma = sigma;
        best_chart = chart;
      }
    }
  }
  if (!(best_sigma > 0.0) || !(best_log < (1.0 - settings.response_margin) * unblurred)) return false;
  MeasuredResponse response = decision.response;
  response.disk_sigma = best_sigma;
  response.chart = best_chart;
  ResponseSamples read = response_samples(instrument, response, reference, settings.epsilon);
  blurred.response = &read;
  const LogRatioFit fit = fit_log_ratio(samples, train, chosen.model, blurred);
  if (!fit.valid) return false;
  const double log = holdout_log(samples, held, FittedBrdf(fit.model.to_parameters()), settings.epsilon, &read);
  if (!(log < (1.0 - settings.response_margin) * decision.candidate_holdout_log)) return false;
  why << "the peak read through a spot of sigma " << best_sigma
      << (best_chart == SpotChart::disk ? " in the projected disk" : " rad on the sphere") << " (held-out log RMS "
      << log << ", against " << decision.candidate_holdout_log << " unblurred); ";
  store = std::move(read);
  chosen = fit;
  decision.candidate_holdout_log = log;
  decision.response = store.response;
  return true;
}

/// The semi-parametric profile (log_ratio_profile.h) at the chosen candidate's scale, with its
/// body: it draws a peak neither GGX nor the pipeline's lobe can (an aperture-blurred top, a tail
/// steeper than GGX's). Replaces `chosen` when it predicts the held-out rows more than 2 % better.
bool refit_profile(const std::vector<PreparedSample>& samples, const std::vector<std::size_t>& train,
                   const std::vector<std::size_t>& held, const RealDataStageSettings& settings,
                   const LogRatioSettings& fit_settings, LogRatioFit& chosen, LogRatioStageReport& decision,
                   std::ostringstream& why) {
  if (!chosen.valid) return false;
  LogRatioSettings profile_settings = fit_settings;
  profile_settings.body = decision.body;
  profile_settings.fixed_lobe = nullptr;
  LogRatioModel start = chosen.model;
  start.lobes.clear();
  const LogRatioFit fit = fit_log_ratio_profile(samples, train, start, profile_settings);
  if (!fit.valid) return false;
  const double log =
      holdout_log(samples, held, FittedBrdf(fit.model.to_parameters()), settings.epsilon, fit_settings.response);
  decision.profile_holdout_log = log;
  return replaces_chosen(fit, log, "the semi-parametric profile refitted on the log ratio", chosen, decision, why);
}

}  // namespace

RealDataDecision refine_for_real_data(const std::vector<PreparedSample>& recorded, const FitParameters& current,
                                      const RealDataStageSettings& settings, SampleValues* current_values) {
  RealDataDecision result;
  LogRatioStageReport& decision = result.report;
  if (settings.holdout_stride < 2) throw InvalidArgument("refine_for_real_data: holdout_stride must be >= 2");
  // Held-out rows: every stride-th sample (from the middle of each run, so the first and last
  // samples of a scan are fitted); the fit uses the rest, thinned evenly to max_fit_samples.
  std::vector<std::size_t> held, fitted, all;
  const std::size_t stride = static_cast<std::size_t>(settings.holdout_stride);
  for (std::size_t j = 0; j < recorded.size(); ++j) {
    (j % stride == stride / 2 ? held : fitted).push_back(j);
  }
  // A lens whose distortion is known (its instrument's calibration): the candidates read the
  // corrected directions from the start, as the current model (fitted to them) does.
  decision.response.distortion = settings.calibrated_distortion;
  const std::vector<PreparedSample> calibrated =
      decision.response.distorted() ? corrected_samples(recorded, decision.response) : std::vector<PreparedSample>{};
  const std::vector<PreparedSample>& samples = calibrated.empty() ? recorded : calibrated;
  auto thin = [&](const std::vector<std::size_t>& rows) { return thin_to(rows, settings.max_fit_samples); };
  if (held.empty() || fitted.empty()) {
    decision.reason = "not tried: too few samples for a held-out split";
    return result;
  }
  // The current model's values at every sample, once (the held-out rows, the screening's and
  // the down-weighted samples read them).
  std::vector<Rgb> own_values;
  if (current_values == nullptr) own_values = model_values(current, samples);
  const std::vector<Rgb>& current_at = current_values != nullptr ? current_values->of(current, samples) : own_values;
  decision.current_holdout_log = holdout_log(samples, held, current_at, settings.epsilon);
  std::ostringstream why;
  if (decision.current_holdout_log <= settings.settled_log) {
    decision.reason = "not tried: the current model's held-out log-ratio RMS is " +
                      std::to_string(decision.current_holdout_log) + " (at rounding)";
    decision.down_weighted = find_down_weighted(samples, current_at, settings);
    return result;
  }
  decision.ran = true;
  LogRatioSettings fit_settings;
  fit_settings.loss = settings.loss;
  fit_settings.delta = settings.delta;
  fit_settings.epsilon = settings.epsilon;
  fit_settings.bounded = true;
  fit_settings.shared_rise = settings.shared_rise;
  fit_settings.neutral_amplitude = settings.neutral_amplitude;
  for (int c = 0; c < 3; ++c) fit_settings.rho_d_floor[c] = settings.floor_fraction * std::max(settings.measured_floor[c], 0.0);
  const char* inadmissible = outside_bounds(current, fit_settings.rho_d_floor);
  const bool invariant = rotation_invariant(current);
  const bool anisotropic_one_azimuth = settings.one_azimuth && !invariant;
  // Outside a physical bound the current model always gives way, unless its lobe is an ellipse
  // measured over several phi_i, which the stage's isotropic lobe cannot draw, or its F exceeds 1
  // by no more than the noise (kSlightExcess): both give way within kInadmissibleTolerance.
  const bool forced = inadmissible != nullptr && !only_slightly_above_one(current, fit_settings.rho_d_floor) &&
                      (invariant || settings.one_azimuth);
  const double tolerance = forced ? 1.0
                           : inadmissible != nullptr ? kInadmissibleTolerance
                           : anisotropic_one_azimuth ? kIsotropyTolerance : 1.0;
  // Screening on small evenly thinned subsets (three starts, the wider body): a candidate that
  // does not come near the current model there is not fitted in full (on a table of the
  // model's own family, or an anisotropic one, that saves most of the stage's time). A current
  // model outside the bounds is not screened against: any admissible candidate replaces it.
  fit_settings.body = settings.body == BodyChoice::lambert    ? BodyKind::lambert
                      : settings.body == BodyChoice::shadowed ? BodyKind::shadowed
                                                              : BodyKind::coated;
  const std::vector<std::size_t> screen_held = thin_to(held, settings.screen_samples);
  const std::vector<std::size_t> screen_fitted = thin_to(fitted, settings.screen_samples);
  LogRatioFit screen = best_fit(samples, screen_fitted, current, fit_settings);
  const double screen_current = holdout_log(samples, screen_held, current_at, settings.epsilon);
  double screen_log =
      screen.valid ? holdout_log(samples, screen_held, FittedBrdf(screen.model.to_parameters()), settings.epsilon) : 0.0;
  if (settings.choose_neutral && screen.valid) {
    // A dielectric's highlight has no colour of its own: one amplitude for every channel
    // unless the rows ask for a coloured F(0) (a metal's) by more than the margin.
    LogRatioSettings neutral_settings = fit_settings;
    neutral_settings.neutral_amplitude = true;
    const LogRatioFit neutral = best_fit(samples, screen_fitted, current, neutral_settings);
    const double neutral_log =
        neutral.valid ? holdout_log(samples, screen_held, FittedBrdf(neutral.model.to_parameters()), settings.epsilon)
                      : 0.0;
    decision.coloured_screen_log = screen_log;
    decision.neutral_screen_log = neutral_log;
    if (neutral.valid && screen_log >= (1.0 - settings.colour_margin) * neutral_log) {
      fit_settings.neutral_amplitude = true;
      screen = neutral;
      screen_log = neutral_log;
    }
  }
  decision.neutral_amplitude = fit_settings.neutral_amplitude;
  if (!screen.valid || (!forced && screen_log > kScreenTolerance * tolerance * screen_current)) {
    std::ostringstream screened;
    screened << "not kept: screened out (on " << screen_held.size() << " held-out rows the candidate's log RMS is "
             << screen_log << " against the current model's " << screen_current << ")";
    decision.reason = screened.str();
    decision.down_weighted = find_down_weighted(samples, current_at, settings);
    return result;
  }
  const std::vector<std::size_t> train = thin(fitted);
  LogRatioFit chosen = fit_bodies(samples, train, held, screen.model, settings, fit_settings, decision);
  // With a lens distortion kept, every later candidate reads the corrected directions.
  const bool own_distortion = choose_distortion(recorded, samples, train, held, settings, fit_settings, chosen, decision, why);
  if (!own_distortion && decision.response.distorted()) {
    why << "the recorded directions read through the instrument's calibrated lens distortion kappa "
        << decision.response.distortion << " (no trial predicted the held-out rows " << 100.0 * settings.distortion_margin
        << " % better); ";
  }
  const std::vector<PreparedSample> corrected =
      own_distortion ? corrected_samples(recorded, decision.response) : std::vector<PreparedSample>{};
  const std::vector<PreparedSample>& instrument = corrected.empty() ? samples : corrected;
  // With a tilt kept, every later candidate is fitted in the sample's frame.
  const std::vector<PreparedSample> turned =
      choose_tilt(instrument, train, held, settings, fit_settings, chosen, decision, why)
          ? turned_samples(instrument, decision.response)
          : std::vector<PreparedSample>{};
  const std::vector<PreparedSample>& frame = turned.empty() ? instrument : turned;
  ResponseSamples response;
  if (choose_response(instrument, frame, train, held, settings, fit_settings, chosen, decision, response, why)) {
    fit_settings.response = &response;
  }
  // The rows of the final refit on every sample (when the candidate is kept).
  std::vector<std::size_t> every(samples.size());
  for (std::size_t j = 0; j < samples.size(); ++j) every[j] = j;
  const std::vector<std::size_t> refit_rows = thin(every);
  std::vector<double> pipeline_lobe;
  const bool pipeline_shape = refit_pipeline_lobe(frame, train, held, refit_rows, current, settings, fit_settings,
                                                  chosen, decision, pipeline_lobe, why);
  const bool profile_shape =
      settings.profile_candidate && refit_profile(frame, train, held, settings, fit_settings, chosen, decision, why);
  if (!chosen.valid) {
    decision.reason = "no admissible candidate (the log-ratio fit found no finite model)";
    decision.down_weighted = find_down_weighted(samples, current_at, settings);
    return result;
  }
  // A current model outside the physical bounds (F above 1, rho_d under the floor) gives way to
  // the admissible candidate: the bounds are the defaults' contract, and a model that breaks
  // them predicts other incidences wrongly even where it matches the held-out rows (they lie
  // between its training rows); an ellipse measured over several phi_i only to a candidate
  // within kInadmissibleTolerance. An anisotropic lobe on a one-phi_i table gives way to the
  // isotropic candidate unless it predicts the held-out rows more than kIsotropyTolerance times
  // better (the data demand the ellipse).
  const bool clearly_better = decision.candidate_holdout_log < (1.0 - settings.margin) * decision.current_holdout_log;
  const bool as_good = decision.candidate_holdout_log <= tolerance * decision.current_holdout_log;
  decision.taken = clearly_better || forced || ((inadmissible != nullptr || anisotropic_one_azimuth) && as_good);
  std::ostringstream head;
  head << (decision.taken ? "kept" : "not kept") << ": " << why.str();
  why.str("");
  why << head.str()
      << (profile_shape ? "the semi-parametric profile" : pipeline_shape ? "the pipeline's lobe" : "GGX") << " with a " << to_string(decision.body)
      << " body fitted by " << to_string(settings.loss) << " on the log ratio predicts the held-out rows (every "
      << stride << "th sample) to log RMS " << decision.candidate_holdout_log << " against the current model's "
      << decision.current_holdout_log << " (kept when more than " << 100.0 * settings.margin << " % lower";
  if (forced) {
    why << ", or always since the current model's " << inadmissible;
  } else if (inadmissible != nullptr) {
    why << ", or up to " << 100.0 * (kInadmissibleTolerance - 1.0) << " % higher since the current model's "
        << inadmissible << " (its lobe is an ellipse measured over several phi_i)";
  } else if (anisotropic_one_azimuth) {
    why << ", or up to " << 100.0 * (kIsotropyTolerance - 1.0)
        << " % higher since the current model's lobe is anisotropic on a one-phi_i table";
  }
  why << ")";
  if (decision.lambert_holdout_log > 0.0 && decision.coated_holdout_log > 0.0) {
    why << "; body lambert " << decision.lambert_holdout_log << ", coated " << decision.coated_holdout_log;
    if (decision.shadowed_holdout_log > 0.0) why << ", shadowed " << decision.shadowed_holdout_log;
  }
  if (decision.neutral_screen_log > 0.0) {
    why << "; amplitude " << (decision.neutral_amplitude ? "one for every channel" : "F(0) per channel")
        << " (screening held-out log RMS " << decision.neutral_screen_log << " with one for every channel, "
        << decision.coloured_screen_log << " with F(0) per channel; one for every channel unless F(0) per channel is more than "
        << 100.0 * settings.colour_margin << " % lower)";
  } else if (decision.neutral_amplitude) {
    why << "; amplitude one for every channel (asked for)";
  }
  if (decision.taken) {
    fit_settings.body = decision.body;
    if (pipeline_shape && !profile_shape) fit_settings.fixed_lobe = &pipeline_lobe;
    const LogRatioFit refit = profile_shape ? fit_log_ratio_profile(frame, refit_rows, chosen.model, fit_settings)
                                            : fit_log_ratio(frame, refit_rows, chosen.model, fit_settings);
    decision.converged = refit.valid ? refit.converged : chosen.converged;
    result.parameters = (refit.valid ? refit.model : chosen.model).to_parameters();
    result.parameters.response = decision.response;
  }
  decision.reason = why.str();
  decision.down_weighted = decision.taken ? find_down_weighted(frame, result.parameters, settings, fit_settings.response)
                                          : find_down_weighted(samples, current_at, settings);
  return result;
}

}  // namespace brdfmap
