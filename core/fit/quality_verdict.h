// The checks a fit of a measurement must pass before its numbers are worth reading, in one
// verdict (fit.json diagnostics.verdict, the CLI's `verdict` line): the diffuse check (no rho_d
// channel below a quarter of the table's measured floor: the lobe's tail cannot stand in for the
// body), the amplitude bound (F <= 1 at every angle) and the log ratio on the fit's own rows
// (above the noise floor of measured paints the fit misses what it was given), and the
// highlight: the brightest measured samples, the part of a rendered sphere a viewer looks at
// first, whose error the table-wide RMS (most samples are body) can hide, in brightness and in
// colour.
#pragma once

#include <cstddef>
#include <string>

#include "fit/fit_quality.h"
#include "math/conventions.h"
#include "model/model_parameters.h"

namespace brdfmap {

struct BrdfTable;

/// Log-ratio RMS on the fit's own rows above which a fit misses them: measured paints' mirror
/// pairs (phi_o against 360 - phi_o, the same reflectance twice) differ by 0.07-0.15 per sample,
/// so a model reproducing the table to within its noise and asymmetry stays below 0.2.
inline constexpr double kLogRatioNoiseFloor = 0.2;
/// A rho_d channel below this fraction of the measured floor has been lost to the lobe.
inline constexpr double kDiffuseFloorFraction = 0.25;
/// The highlight: the brightest kHighlightFraction of the observed samples (by the mean of
/// their channels), at least kMinHighlightSamples.
inline constexpr double kHighlightFraction = 0.005;
inline constexpr std::size_t kMinHighlightSamples = 20;
/// A highlight whose median log ratio exceeds this in magnitude (25 % too bright, 20 % too dim) is
/// missed: twice the mirror pairs' typical disagreement, so noise alone does not trip it.
inline constexpr double kHighlightTolerance = 0.223;
/// A highlight whose channels' median log ratios differ by more than this (20 % between the
/// brightest and the dimmest channel) is tinted: a white clear-coat highlight rendered pink. The
/// channels of one sample share its noise, so their spread is far below the mirror pairs'.
inline constexpr double kHighlightTintTolerance = 0.182;
/// The measured peak's width about the mirror direction (HighlightCheck::channel_peak_width_deg)
/// is taken over the samples whose half vector lies within this angle of the normal (deg).
inline constexpr double kPeakWidthCapDeg = 8.0;
/// A tinted highlight's line says the measured channels' peaks differ in width when the widest
/// is more than this fraction wider than the narrowest.
inline constexpr double kPeakWidthSpread = 0.15;

/// The fit against the brightest measured samples.
struct HighlightCheck {
  std::size_t samples = 0;       ///< samples in the highlight (0: none observed)
  /// The median over them of the channels' mean ln((f + eps)/(m + eps)): < 0 too dim. The
  /// median, since an instrument's artifact (a column staying bright where the others fall) puts
  /// a minority of samples among the brightest that no model should follow.
  double median_log_ratio = 0.0;
  double rms_log_ratio = 0.0;    ///< RMS of the same
  /// Per channel, the median over them of ln((f_c + eps)/(m_c + eps)): the highlight's colour
  /// as fitted against as measured (a coloured specular where the measured one is white).
  Rgb channel_median_log_ratio{0.0, 0.0, 0.0};
  /// The largest minus the smallest of channel_median_log_ratio.
  double tint() const;
  /// Per channel, the measured peak's RMS width about the mirror (deg): theta_h, the half
  /// vector's angle from the normal, weighted by the value above the fitted body (rho_d / pi)
  /// over the samples with theta_h < kPeakWidthCapDeg. A material's specular peak is one shape
  /// at every wavelength; an instrument that reads each wavelength through a spot of its own
  /// (a lens's chromatic spread) measures three, which one lobe for every channel cannot draw,
  /// and the brightest samples' colours then differ from the fit's. Measured for a tinted
  /// highlight only (judge_fit); 0 otherwise.
  Rgb channel_peak_width_deg{0.0, 0.0, 0.0};
  /// The widest of channel_peak_width_deg over the narrowest, minus 1 (0 when not measured).
  double peak_width_spread() const;
  double threshold = 0.0;        ///< the smallest measured value (channel mean) in the highlight, 1/sr
  double theta_i_min_deg = 0.0, theta_i_max_deg = 0.0;  ///< the incidences they were measured at
};
/// Samples that read dark in every channel (at most kDarkValue) where the fit, as the instrument
/// reads it, predicts more than kDarkPrediction in some channel: a detector or its arm in the
/// beam's path near grazing, a beam dump, a dropout. No reflectance model predicts them, and the
/// log ratio, which weighs every direction alike, counts each at ln(50) or more per channel: three
/// such rows beside a gonioreflectometer's grazing peak can hold a third of a table's error.
inline constexpr double kDarkValue = 1e-3;       ///< 1/sr, the log ratio's offset
inline constexpr double kDarkPrediction = 0.05;  ///< 1/sr, fifty times it
/// The verdict line names the dark samples when they hold at least this share of the squared
/// log ratio (or the fit misses its rows).
inline constexpr double kDarkShare = 0.05;

struct DarkSamples {
  std::size_t samples = 0;             ///< 0: none
  double share = 0.0;                  ///< their part of the squared log ratio over every observed sample
  double log_ratio_rms_without = 0.0;  ///< the log-ratio RMS over the other samples
  double max_measured = 0.0;           ///< the largest value they read, 1/sr
  double predicted_min = 0.0, predicted_max = 0.0;  ///< the fit's largest channel there, 1/sr
  double theta_i_min_deg = 0.0, theta_i_max_deg = 0.0, theta_o_min_deg = 0.0, theta_o_max_deg = 0.0;
};

struct QualityVerdict {
  Rgb measured_floor{0.0, 0.0, 0.0};  ///< the separation's rho_d (diffuse_separation.h)
  bool diffuse_lost = false;          ///< some rho_d_c < kDiffuseFloorFraction * measured floor
  double max_amplitude = 0.0;         ///< max over channels and angles of F
  bool amplitude_above_one = false;   ///< max_amplitude > 1 (beyond rounding)
  bool misses_rows = false;           ///< quality.log_ratio_rms > kLogRatioNoiseFloor
  HighlightCheck highlight;
  bool highlight_missed = false;      ///< |highlight.median_log_ratio| > kHighlightTolerance
  bool highlight_tinted = false;      ///< highlight.tint() > kHighlightTintTolerance
  DarkSamples dark;
  /// Every check passes (the line may still name dark samples, which fail none).
  bool passes() const {
    return !(diffuse_lost || amplitude_above_one || misses_rows || highlight_missed || highlight_tinted);
  }
  /// One line naming every failed check (empty when all pass).
  std::string line;
};

/// Judges `parameters` (the kept fit) with `quality` (assessed on `table` with the fit as the
/// instrument reads it, as_measured: the dark samples' share of its squared log ratio is taken
/// from it).
QualityVerdict judge_fit(const BrdfTable& table, const FitParameters& parameters, const FitQuality& quality);
/// The same with the table's measured floor given: estimate_diffuse_albedo(table) with the
/// default settings, as the fitter has it already (the separation is a pass over the table).
QualityVerdict judge_fit(const BrdfTable& table, const FitParameters& parameters, const FitQuality& quality,
                         const Rgb& measured_floor);

}  // namespace brdfmap
