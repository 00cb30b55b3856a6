// Entry point of the reconstruction: fit the semi-parametric Ashikhmin-Shirley model of
// Hara, Inoue and Urahama to a BrdfTable by MAP-EM (docs/method.md section 2).
//
// CONTRACT used by the CLI, the renderer and the service (the fitter may add, not rename):
//   FitProgress, ProgressCallback, FitResult (fit_result.h), fit_brdf(), FittedBrdf.
#pragma once

#include <functional>
#include <limits>
#include <memory>
#include <string>

#include "fit/fit_options.h"
#include "fit/fit_result.h"
#include "table/brdf_table.h"

namespace brdfmap {

/// Progress of a running fit, reported to the callback after every inner EM iteration batch.
struct FitProgress {
  /// "diffuse", "binning", "closed_form", "em", "ggx_refinement", "noise_refit", "done"
  std::string stage;
  int outer_iteration = 0;
  int inner_iteration = 0;
  /// The stage's objective: the MAP objective (eq. 20) in "em" (and "done" after EM), the
  /// previous iteration's weighted squared error in "closed_form", the unweighted GGX fit's
  /// weighted squared error in "noise_refit"; NaN where there is none.
  double objective = std::numeric_limits<double>::quiet_NaN();
  double fraction = 0.0;    ///< rough fraction of the work done, 0..1
};

/// Return false to cancel the fit; the fitter then throws Cancelled.
using ProgressCallback = std::function<bool(const FitProgress&)>;

/// Fits the model. Never throws for numerical trouble: a fit that fails is a FitResult with
/// status FitStatus::failed and a reason. Throws InvalidArgument for invalid options and
/// Cancelled when the callback asks to stop.
FitResult fit_brdf(const BrdfTable& table, const FitOptions& options,
                   const ProgressCallback& progress = {});

}  // namespace brdfmap
