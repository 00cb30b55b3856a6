// The fit stage real measurements need (docs/fitting.md "Robust log-ratio stage"): the robust
// log-ratio fit of an isotropic GGX lobe, a bounded amplitude and a body reflection
// (log_ratio_fit.h), compared with the pipeline's current model on rows neither was chosen by,
// and kept only when it predicts them clearly better.
//
// Measured tables are not the model's family: the body falls off towards grazing, the
// amplitude a free rise fits from a few incidences grows past a mirror's, the peak is blurred by
// the instrument's aperture and some columns carry artifacts. The pipeline before this stage fits
// by cos^2-weighted squared error, which the bright peak dominates: a lost diffuse or a rise of
// F(90) = 10 costs it little. This stage fits what a viewer sees (the log ratio), robustly,
// within physical bounds (F <= 1, rho_d not below a quarter of the measured floor) and decides
// on held-out rows: every `holdout_stride`-th sample is left out of the candidate's fit, and the
// candidate replaces the current model when its log-ratio RMS on those rows is lower by more
// than `margin` (the current model was fitted to them, so the test favours it), or whenever the
// current model breaks a bound (F above 1 at some angle, a rho_d channel under the floor, an
// anisotropic lobe on a one-phi_i table) and does not reproduce the rows to rounding. The body
// (lambert or coated) is chosen the same way. The samples the robust loss down-weights are
// reported: how many, in which channel, in which theta_i x theta_o cell.
#pragma once

#include <array>
#include <cstddef>
#include <string>
#include <vector>

#include "fit/fit_options.h"
#include "fit/log_ratio_fit.h"
#include "fit/prepared_sample.h"
#include "fit/sample_values.h"
#include "model/model_parameters.h"

namespace brdfmap {

struct RealDataStageSettings {
  RobustLoss loss = RobustLoss::soft_l1;
  double delta = 0.3;     ///< scale of the robust loss (log-ratio units)
  double epsilon = 1e-3;  ///< offset of the log ratio (1/sr)
  BodyChoice body = BodyChoice::automatic;
  /// The measured diffuse floor per channel (the separation's rho_d, diffuse_separation.h); the
  /// candidate's rho_d stays at or above floor_fraction of it.
  Rgb measured_floor{0.0, 0.0, 0.0};
  double floor_fraction = 0.25;
  /// Every sample has the same phi_i and the user left the isotropy to the data: a lobe that is
  /// not rotation invariant about the normal is then outside the bounds like F > 1.
  bool one_azimuth = false;
  int holdout_stride = 5;               ///< every 5th sample is held out
  std::size_t max_fit_samples = 8000;   ///< larger tables are thinned evenly for the fit
  std::size_t screen_samples = 2000;    ///< the screening fit's and its held-out rows' size
  double margin = 0.1;                  ///< the candidate must be this much lower on held-out rows
  /// Below this held-out log-ratio RMS the current model is at rounding or noise-free: no
  /// candidate can beat it by the margin, the stage does not fit.
  double settled_log = 1e-3;
  /// Also try the semi-parametric profile fitted on the log ratio (log_ratio_profile.h).
  bool profile_candidate = true;
  /// One Fresnel rise for every channel in every candidate (fit/shared_rise.h).
  bool shared_rise = true;
  /// One amplitude for every channel in every candidate (fit/shared_rise.h: neutral).
  bool neutral_amplitude = false;
  /// Choose between one amplitude for every channel and one F(0) per channel (with the shared
  /// or per-channel rise above) on the screening's held-out rows: the neutral one unless the
  /// coloured one is more than colour_margin lower there (`--rise auto`).
  bool choose_neutral = false;
  double colour_margin = 0.03;
  /// Trial spot sizes of the instrument's response (model/measured_response.h), each on the
  /// disk and on the sphere; empty: the values are read as the material's.
  std::vector<double> disk_sigmas = {0.01, 0.02, 0.03, 0.04, 0.05};
  /// The charts the spot is tried on (empty: no spot).
  std::vector<SpotChart> spot_charts = {SpotChart::disk, SpotChart::sphere};
  /// A response is kept when its candidate is this much lower on the held-out rows (a spot
  /// that only smooths the noise of a model's own family gains 5-7 %; a real instrument's 6-30 %).
  double response_margin = 0.05;
  /// Trial radial distortions kappa of an imaging instrument's lens (model/measured_response.h
  /// to_true_direction), tried only where the spot's chart is the projected disk (a lens images
  /// the hemisphere): each on the screening's thinned rows (equally spaced; the one the
  /// candidate reads through already is not refitted), the best (refined between its
  /// neighbours) on every training row, kept when its candidate is distortion_margin lower on
  /// the held-out rows. Empty: none.
  std::vector<double> distortions = {0.0, 0.01, 0.02, 0.03, 0.04, 0.05, 0.06};
  double distortion_margin = 0.01;
  /// The distortion the instrument's lens is known to have (instrument_lens_distortion): the
  /// candidates read the directions through it, and a trial replaces it only by the margin.
  double calibrated_distortion = 0.0;
  /// Try the distortions whatever the spot's charts (`--lens fit`).
  bool any_lens = false;
  /// Also try the sample's tilt (model/measured_response.h), kept when its candidate is
  /// tilt_margin lower on the held-out rows: 3 % (a spurious tilt of about 0.1 deg gains
  /// 0.6-2 % on a noisy untilted truth), kLensTiltMargin for a lens-imaging instrument.
  bool fit_tilt = true;
  double tilt_margin = 0.03;
};

/// The tilt margin for a lens-imaging instrument (a spot on the projected disk, such as a
/// Light Tec Mini-Diff): the rows at normal incidence near the peak, where a tilt offsets every
/// ring, are about 2 % of its table (180 of 10,800 on a paint), too few to move the held-out log
/// of the whole table by 3 %, while they hold nearly all of an azimuth gap's peak-weighted error.
inline constexpr double kLensTiltMargin = 0.0;

/// The samples the robust loss down-weights under the kept model (weight < kDownWeighted).
struct DownWeightedSamples {
  std::size_t values = 0;  ///< (sample, channel) values down-weighted
  std::size_t compared = 0;  ///< values compared
  std::array<std::size_t, 3> per_channel{};
  /// The 15-degree theta_i x theta_o cell holding most of them (all 0 when values is 0).
  double theta_i_min_deg = 0.0, theta_i_max_deg = 0.0, theta_o_min_deg = 0.0, theta_o_max_deg = 0.0;
  std::size_t in_region = 0;
  double threshold = 0.0;  ///< |log ratio| beyond which a value is down-weighted
};

/// What the stage compared and decided (FitDiagnostics::log_ratio, fit.json
/// diagnostics.log_ratio).
struct LogRatioStageReport {
  bool ran = false;    ///< the candidate was fitted (false: not run or the current model settled)
  bool taken = false;  ///< the candidate replaced the current model
  double current_holdout_log = 0.0;    ///< the current model's log-ratio RMS on the held-out rows
  double candidate_holdout_log = 0.0;  ///< the chosen candidate's
  double lambert_holdout_log = 0.0, coated_holdout_log = 0.0;  ///< 0 when not fitted
  double shadowed_holdout_log = 0.0;                            ///< 0 when not fitted
  double profile_holdout_log = 0.0;  ///< the semi-parametric profile's; 0 when not fitted
  BodyKind body = BodyKind::lambert;   ///< the candidate's body
  /// Each trial spot size and its GGX candidate's held-out log RMS (empty when none was tried).
  struct ResponseTrial {
    double disk_sigma = 0.0;
    double holdout_log = 0.0;
    SpotChart chart = SpotChart::disk;
  };
  std::vector<ResponseTrial> response_trials;
  double tilt_holdout_log = 0.0;       ///< the tilted GGX candidate's; 0 when not fitted
  /// Each trial lens distortion and its GGX candidate's held-out log RMS on the screening rows,
  /// the first the undistorted one (empty when none was tried), and the best one's refitted on every training row (0 when
  /// not fitted).
  struct DistortionTrial {
    double distortion = 0.0;
    double holdout_log = 0.0;
  };
  std::vector<DistortionTrial> distortion_trials;
  double distortion_holdout_log = 0.0;
  /// The amplitude the candidates carry: one for every channel (neutral) or F(0) per channel.
  bool neutral_amplitude = false;
  /// Under `--rise auto`: the screening candidates' held-out log RMS with one amplitude for
  /// every channel and with F(0) per channel (0 when not compared).
  double neutral_screen_log = 0.0, coloured_screen_log = 0.0;
  MeasuredResponse response;           ///< the kept candidate's (identity when none was kept)
  bool converged = false;              ///< the kept candidate's fit stopped moving (not its cap)
  DownWeightedSamples down_weighted;   ///< under the kept model
  std::string reason;                  ///< one sentence: what was compared, what was kept
};

struct RealDataDecision {
  LogRatioStageReport report;
  FitParameters parameters;  ///< the candidate refitted on all samples (when report.taken)
};

/// The stage. `current` is the pipeline's model (any density form FittedBrdf evaluates);
/// `current_values`, when given, the values of the models last compared with these samples
/// (sample_values.h), the current model's read from it.
RealDataDecision refine_for_real_data(const std::vector<PreparedSample>& recorded, const FitParameters& current,
                                      const RealDataStageSettings& settings, SampleValues* current_values = nullptr);

/// The down-weighted samples of `model` (log_ratio_fit.h's residuals under `settings`' loss),
/// compared as the fit read them: through `response` (the spot's nodes) when it is not null.
DownWeightedSamples find_down_weighted(const std::vector<PreparedSample>& samples, const FitParameters& model,
                                       const RealDataStageSettings& settings,
                                       const ResponseSamples* response = nullptr);
/// The same from the model's values at the samples (without a response).
DownWeightedSamples find_down_weighted(const std::vector<PreparedSample>& samples, const std::vector<Rgb>& model_values,
                                       const RealDataStageSettings& settings);

}  // namespace brdfmap
