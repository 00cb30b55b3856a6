// Running one reconstruction method over the benchmark suite: fit every case (timed, median of
// repeated runs), score it on the dense directions, and average over the cases.
#pragma once

#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "common/bench_support.h"
#include "fit/fit_options.h"
#include "fit/fit_result.h"
#include "suite/material_suite.h"
#include "suite/scoring.h"

namespace brdfmap::bench {

/// A fitted reconstruction. `brdf` is null when the fit failed (then `note` says why).
struct FittedModel {
  std::shared_ptr<const BrdfFunction> brdf;
  long parameter_count = 0;
  std::string note;
};

/// Fits one table.
using FitFunction = std::function<FittedModel(const BrdfTable&)>;

/// One method on one case.
struct CaseResult {
  std::string case_name;
  Score score;
  Timing fit_time;
  long parameter_count = 0;
  bool failed = false;
  std::string note;
};

/// One method on the whole suite.
struct MethodResult {
  std::string method;
  std::vector<CaseResult> cases;
  Score mean_score;            ///< arithmetic means over the cases that did not fail
  double mean_fit_seconds = 0.0;
  double mean_parameter_count = 0.0;
  int failed_cases = 0;
};

/// How many times a fit is timed: `repeats` runs when the first one is shorter than
/// `repeat_below_seconds`, otherwise the first run alone.
struct RepeatPolicy {
  int repeats = 3;
  double repeat_below_seconds = 1.0;
};

/// Truth values of every case's material (cases share materials).
std::vector<TruthValues> suite_truths(const std::vector<SuiteCase>& cases);

/// Fits and scores `fit` on every case; `progress` (may be empty) receives one line per case.
MethodResult run_method(const std::string& name, const FitFunction& fit,
                        const std::vector<SuiteCase>& cases,
                        const std::vector<TruthValues>& truths, const RepeatPolicy& policy,
                        const std::function<void(const std::string&)>& progress = {});

/// fit_brdf with `options`, as a FitFunction (FittedBrdf with the default tabulated g).
FitFunction brdfmap_fit_function(const FitOptions& options);

/// Number of stored parameters of a brdfmap fit: rho_d and R_s per channel, and per lobe
/// the M + N mixture weights, two offsets, two spacings, rho_s (and phi0 of a rotated form).
long brdfmap_parameter_count(const FitParameters& parameters);

}  // namespace brdfmap::bench
