// The outer loop of the MAP-EM reconstruction (docs/method.md section 2), run on the candidate
// of a FitState: per iteration, bin d (density_binning.h; the closed form reads the samples
// instead), fit the lobe's shape (shape_stage.h), recompute <h.n> and g (shadowing_table.h),
// fit the amplitude (amplitude_stage.h), until the model's predictions at the samples change
// by less than the tolerance (relative RMS) or the iteration cap.
#pragma once

#include <optional>
#include <string>

#include "fit/fit_state.h"
#include "fit/shape_stage.h"

namespace brdfmap {

/// Runs up to `max_outer` iterations of `shape` on FitState::model, continuing its iteration
/// count; sets its convergence. The first call of a fit with a rotated form first orients the
/// lobe (lobe_orientation.h). Returns why the fit failed, or nothing.
std::optional<std::string> run_outer_loop(FitState& state, ShapeStage& shape, int max_outer);

}  // namespace brdfmap
