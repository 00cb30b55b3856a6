// fit_brdf: the outer loop of the MAP-EM reconstruction (METHOD.md section 2).
#include "fit/fitter.h"

namespace brdfmap {

FitResult fit_brdf(const BrdfTable& table, const FitOptions& options,
                   const ProgressCallback& progress) {
  FitResult result;
  result.options = resolve_quality_preset(options);
  result.diagnostics.status = FitStatus::failed;
  result.diagnostics.reason = "fitter not implemented yet";
  result.diagnostics.observed_samples = table.observed_count();
  result.diagnostics.missing_samples = table.missing_count();
  (void)progress;
  return result;
}

}  // namespace brdfmap
