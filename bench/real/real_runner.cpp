#include "real/real_runner.h"

#include <time.h>

#include <algorithm>
#include <cmath>
#include <memory>

#include "baselines/ggx_baseline.h"
#include "baselines/tabulated_ndf_baseline.h"
#include "common/bench_support.h"
#include "fit/fitter.h"
#include "formats/read_any_table.h"
#include "table/channel_artifact.h"
#include "math/errors.h"
#include "model/fitted_brdf.h"
#include "model/measured_response.h"
#include "real/real_mirror_floor.h"
#include "real/real_ring_reference.h"

namespace brdfmap::bench {
namespace {

const RealProtocol& protocol_of(Instrument instrument, const std::string& key) {
  for (const RealProtocol& p : real_protocols()) {
    if (p.instrument == instrument && p.key == key) return p;
  }
  throw InvalidArgument(std::string("no protocol '") + key + "' for " + to_string(instrument) +
                        " files");
}

/// The largest F_c(c) = r0_c + rise_c (1 - c)^n over channels and c in [0, 1]: (1 - c)^n runs
/// over [0, 1], so F's extremes are r0 and r0 + rise.
double max_amplitude(const FitParameters& p) {
  double out = 0.0;
  for (int c = 0; c < 3; ++c)
    out = std::max({out, p.fresnel_r0[c], p.fresnel_r0[c] + p.fresnel_rise[c]});
  return out;
}

/// CPU seconds of the calling thread: a fit runs on one thread, so this is its own work, less
/// disturbed than wall time by the other processes of a shared machine.
double thread_cpu_seconds() {
  timespec t{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec);
}

/// Adds the time since (wall0, cpu0) to `run`.
void add_fit_time(RealRun& run, double wall0, double cpu0) {
  run.fit_wall_seconds += now_seconds() - wall0;
  run.fit_seconds += thread_cpu_seconds() - cpu0;
}

/// A fitted model of `method` on `training` (its fit time added to `run`).
std::shared_ptr<const BrdfFunction> fit_method(const RealMethod& method, const BrdfTable& training,
                                               RealRun& run, FitParameters* parameters) {
  const double t0 = now_seconds(), cpu0 = thread_cpu_seconds();
  std::shared_ptr<const BrdfFunction> model;
  if (method.brdfmap) {
    const FitResult result = fit_brdf(training, method.options);
    add_fit_time(run, t0, cpu0);
    if (result.diagnostics.status == FitStatus::failed) {
      run.failed = true;
      run.note = "fit failed: " + result.diagnostics.reason;
      return nullptr;
    }
    if (result.diagnostics.status != FitStatus::converged && run.note.empty()) {
      run.note = to_string(result.diagnostics.status);
    }
    *parameters = result.parameters;
    // The held-out rows are measurements: predicted as the instrument reads the material.
    model = std::make_shared<AsMeasuredBrdf>(std::make_shared<FittedBrdf>(result.parameters),
                                             result.parameters.response);
  } else if (method.b2) {
    model = std::make_shared<TabulatedNdfBrdf>(fit_tabulated_ndf(training));
    add_fit_time(run, t0, cpu0);
  } else {
    model = std::make_shared<GgxBaselineBrdf>(fit_ggx_baseline(training).parameters);
    add_fit_time(run, t0, cpu0);
  }
  return model;
}

/// Scores the rows not in `excluded` (sorted) into `sums`.
void add_rows_outside(const BrdfTable& table, const std::vector<std::size_t>& rows,
                      const std::vector<std::optional<Rgb>>& predicted, const std::vector<std::size_t>& excluded,
                      ErrorSums& sums) {
  std::vector<std::size_t> kept_rows;
  std::vector<std::optional<Rgb>> kept_predictions;
  for (std::size_t r = 0; r < rows.size(); ++r) {
    if (std::binary_search(excluded.begin(), excluded.end(), rows[r])) continue;
    kept_rows.push_back(rows[r]);
    kept_predictions.push_back(predicted[r]);
  }
  add_rows(table, kept_rows, kept_predictions, sums);
}

}  // namespace

RealCase load_real_case(const RealFile& file, const std::string& path,
                        const std::vector<std::string>& protocol_keys,
                        ChannelMode mini_diff_channels, std::uint64_t seed) {
  RealCase out;
  out.file = file;
  out.path = path;
  ReadOptions read;
  read.format = file.instrument == Instrument::rgl ? TableFormat::rgl : TableFormat::astm;
  // Why: the Cornell files have 31 bands, which only the spectral mapping turns into 3
  // channels; the Mini-Diff's 3 wavelength columns can be scored as they are.
  read.channels =
      file.instrument == Instrument::mini_diff ? mini_diff_channels : ChannelMode::automatic;
  out.table = read_any_table_file(path, read);
  out.kept = kept_rows(out.table, file.instrument);
  out.floor = measured_floor(out.table, out.kept);
  out.artifact_rows = detect_channel_artifact(out.table).samples;
  for (const std::string& key : protocol_keys) {
    const RealProtocol& protocol = protocol_of(file.instrument, key);
    std::vector<RealFold> folds = split_protocol(protocol, out.table, out.kept, seed);
    // The floor's rows are the scored ones: the held-out rows, or every kept row for "full"
    // (its training rows); partners among the kept rows, whichever fold holds them.
    std::vector<std::size_t> scored;
    for (const RealFold& fold : folds) {
      const std::vector<std::size_t>& rows = key == "full" ? fold.training : fold.held;
      scored.insert(scored.end(), rows.begin(), rows.end());
    }
    if (const std::optional<RealScore> mirror = mirror_floor_score(out.table, scored, out.kept))
      out.mirror_floor[key] = *mirror;
    if (key != "full") {
      ErrorSums sums, outside;
      for (const RealFold& fold : folds) {
        add_rows(out.table, fold.held, fold.baseline, sums);
        add_rows_outside(out.table, fold.held, fold.baseline, out.artifact_rows, outside);
      }
      out.baseline[key] = sums.score();
      out.baseline_outside_artifact[key] = outside.score();
      if (const auto ring = normal_ring_reference(out.table, folds, RingMean::training)) out.ring_training[key] = *ring;
      if (const auto ring = normal_ring_reference(out.table, folds, RingMean::held_out)) out.ring_floor[key] = *ring;
    }
    out.folds[key] = std::move(folds);
  }
  return out;
}

RealRun run_real_method(const RealCase& real_case, const std::string& protocol_key,
                        const RealMethod& method) {
  RealRun run;
  ErrorSums held, training, held_outside, training_outside;
  const std::vector<RealFold>& folds = real_case.folds.at(protocol_key);
  for (std::size_t k = 0; k < folds.size(); ++k) {
    const RealFold& fold = folds[k];
    std::shared_ptr<const BrdfFunction> model;
    FitParameters parameters;
    try {
      model = fit_method(method, training_table(real_case.table, fold.training), run, &parameters);
    } catch (const std::exception& e) {
      run.failed = true;
      run.note = e.what();
    }
    ++run.fits;
    if (!model) break;
    const std::vector<std::optional<Rgb>> predicted =
        predict_rows(*model, real_case.table, fold.held);
    add_rows(real_case.table, fold.held, predicted, held);
    add_rows_outside(real_case.table, fold.held, predicted, real_case.artifact_rows, held_outside);
    for (std::size_t r = 0; method.keep_predictions && r < fold.held.size(); ++r) {
      if (predicted[r]) run.predictions.push_back({fold.held[r], *predicted[r]});
    }
    const std::vector<std::optional<Rgb>> fitted = predict_rows(*model, real_case.table, fold.training);
    add_rows(real_case.table, fold.training, fitted, training);
    add_rows_outside(real_case.table, fold.training, fitted, real_case.artifact_rows, training_outside);
    if (!method.brdfmap) continue;
    if (k == 0) run.rho_d = parameters.rho_d;
    run.max_amplitude = std::isnan(run.max_amplitude)
                            ? max_amplitude(parameters)
                            : std::max(run.max_amplitude, max_amplitude(parameters));
    for (int c = 0; c < real_case.table.channel_count; ++c) {
      if (real_case.floor[c] <= 0.0) continue;
      const double ratio = parameters.rho_d[c] / real_case.floor[c];
      run.rho_d_floor_ratio =
          std::isnan(run.rho_d_floor_ratio) ? ratio : std::min(run.rho_d_floor_ratio, ratio);
    }
    // Every fit's spread on every kept row (the goal reads the full fit's): of the material, since
    // the instrument's response (a tilted sample) is not turned with the material.
    const double spread = isotropy_spread(FittedBrdf(parameters), real_case.table, real_case.kept);
    run.isotropy_spread =
        std::isnan(run.isotropy_spread) ? spread : std::max(run.isotropy_spread, spread);
  }
  run.held = held.score();
  run.training = training.score();
  run.held_outside_artifact = held_outside.score();
  run.training_outside_artifact = training_outside.score();
  return run;
}

}  // namespace brdfmap::bench
