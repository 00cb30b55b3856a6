// The fitter's step for the robust log-ratio stage (real_data_refinement.h): settings from the
// options, the candidate compared with the pipeline's model, and the diagnostics it leaves.
#pragma once

#include <map>
#include <string>

#include <vector>

#include "fit/fit_options.h"
#include "fit/fit_result.h"
#include "fit/prepared_sample.h"
#include "fit/sample_values.h"

namespace brdfmap {

/// Runs the stage unless the options turn it off (log_ratio_stage off, isotropy anisotropic,
/// per-channel lobes: the stage's lobe is one isotropic GGX; a density form other than elliptical
/// or a profile other than auto, or Schlick's amplitude: a lobe or amplitude the user chose is
/// kept). An anisotropic lobe the pipeline
/// chose is compared like any other: on a one-phi_i scan a noisy azimuthal pattern can pass for
/// an ellipse, and only the held-out rows tell. Fills diag.log_ratio; when the candidate is kept,
/// replaces `params` and sets diag.isotropic. Returns whether it was kept (the caller records it
/// in the isotropy and amplitude decisions, fit_decisions.h). `separated_rho_d` is the diffuse
/// separation's rho_d; the measured floor per channel is the larger of it and pi times the 5th
/// percentile of the samples' values. `one_azimuth`: every sample has the same phi_i (with
/// isotropy auto, an anisotropic lobe then breaks the bounds). `metadata` is the table's (its
/// instrument's name chooses the chart of the measured response's spot under auto).
/// The calibrated lens distortion (model/measured_response.h) the fit reads the table through:
/// instrument_lens_distortion of the table's instrument (its ASTM SYSTEM_NAME) under `--lens
/// auto`, 0 when the options turn the measured response off, ask for another lens mode, or the
/// instrument's lens is not known.
double lens_calibration(const FitOptions& options, const std::map<std::string, std::string>& metadata);

/// `samples` are the recorded ones (not corrected by lens_calibration: the stage does that and
/// tries other distortions against it); `params`, the pipeline's model, was fitted to the
/// corrected ones.
/// `values`, when given, holds the values of the models last compared with the fit's samples
/// (sample_values.h: the corrected ones when the lens is calibrated, as the stage reads them):
/// the stage reads those of `params` from it.
bool apply_log_ratio_stage(const std::vector<PreparedSample>& samples, const FitOptions& options,
                           const Rgb& separated_rho_d, bool one_azimuth,
                           const std::map<std::string, std::string>& metadata, FitParameters& params,
                           FitDiagnostics& diag, SampleValues* values = nullptr);

}  // namespace brdfmap
