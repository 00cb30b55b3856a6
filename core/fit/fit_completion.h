// Step 6, the last of the fit pipeline (fitter.cpp): notes on the kept model (a lobe at the grid's
// resolution limit, R_s outside its range, F above its physical bound, the instrument's response), the status and its
// reason, the observed-sample quality and the stage timings.
#pragma once

#include <optional>

#include "fit/fit_quality.h"
#include "fit/fit_state.h"

namespace brdfmap {

/// Sets amplitude_exceeds_bound (with its note) when some channel's F can exceed 1.
void check_amplitude_bound(const FitParameters& params, FitDiagnostics& diag);

/// A note naming the instrument's response the fit found (none for the identity); a lens distortion
/// equal to `calibration`'s is named the instrument's calibration.
void note_response(const FitParameters& params, const MeasuredResponse& calibration, FitDiagnostics& diag);

/// Completes diag for the kept candidate; `quality` is its observed-sample quality when the
/// profile selection measured it (else it is assessed here).
void complete_fit(FitState& state, const std::optional<FitQuality>& quality);

}  // namespace brdfmap
