// Options of the MAP-EM fit (docs/method.md section 2). The struct's initialisers are the
// defaults and the enumerations' names are declared here once (EnumNames); the option table
// (fit/fit_option_table.h) reads both and holds each option's range, which `validate()` checks,
// throwing InvalidArgument naming the option when a value is outside it.
#pragma once

#include <string>

#include "math/enum_names.h"
#include "model/model_parameters.h"

namespace brdfmap {

/// How cells of the observed distribution d(theta_h, phi_h) without any sample are treated.
enum class MissingMode {
  prior,  ///< the paper: missing cells count as zeros, the Dirichlet prior fills the hole
  em,     ///< EM for incomplete data: missing cells are left out of the likelihood / imputed
  both,   ///< EM for incomplete data and the Dirichlet prior together
};


/// How the specular amplitude F_c(k.h) = a_c + b_c (1 - k.h)^n is fitted per channel (n: RiseExponent).
enum class AmplitudeMode {
  free,     ///< a_c >= 0, a_c + b_c >= 0 (F >= 0 at every angle), least squares
  bounded,  ///< as free, with a_c <= 1 and a_c + b_c <= 1 (F never above 1: energy conserving)
  schlick,  ///< the paper: b_c = 1 - a_c, a_c = R_s from the candidate grid (docs/method.md eq. 3)
};

/// The exponent n of the amplitude's rise term (1 - k.h)^n (model/model_parameters.h).
enum class RiseExponent {
  /// Once the amplitude dims towards grazing (some b_c < 0) the closed-form profile tries both
  /// and keeps n = 1 only when it fits the observed samples clearly better (closed_form_fit.h,
  /// kLinearRiseTolerance); otherwise, and for the mixture profile, n = 5.
  automatic,
  schlick,  ///< n = 5, Schlick's Fresnel rise
  linear,   ///< n = 1 (with amplitude free or bounded only)
};

/// Whether the fitted density may differ between azimuths.
enum class Isotropy {
  /// Decided from the data; a table declared isotropic or isotropic by its layout (MERL) is
  /// fitted isotropic. A single-phi_i table is decided from the data too (its half vectors
  /// cover every azimuth).
  automatic,
  isotropic,    ///< rotation invariant about the normal
  anisotropic,  ///< the density's axes and widths are fitted
};


/// Which profile the elliptical form fits.
enum class ProfileMode {
  /// Both; the closed form is kept unless the mixture reproduces the observed samples clearly
  /// better (fitter.cpp, kProfileTolerance).
  automatic,
  mixture,    ///< the mixture only
  student_t,  ///< the closed form only
};

/// The closed-form profile's tail index nu (fit/ggx_refinement.h).
enum class TailIndex {
  /// The lobe is refined as GGX (nu = 1) and kept so unless its weighted squared error is more
  /// than kGgxTolerance (fitter.cpp) above the free nu's.
  automatic,
  ggx,   ///< nu = 1: GGX with Smith masking whenever the refinement is admissible
  free,  ///< nu as the closed form fitted it
};

/// The GGX refinement's weighting of noisy samples (fit/noise_model.h).
enum class NoiseWeighting {
  /// When the kept GGX fit leaves residuals above rounding, the noise var = sigma_a^2 +
  /// sigma_r^2 f^2 is estimated from them and the lobe refitted with cos^2 theta_i / var as
  /// each sample's weight.
  automatic,
  off,  ///< the weight is cos^2 theta_i alone
};

/// The robust log-ratio stage (fit/real_data_refinement.h): its loss, or off.
enum class LogRatioStage {
  soft_l1,  ///< soft-l1 on the log ratio
  huber,    ///< Huber's loss on the log ratio
  cauchy,   ///< Cauchy's (Lorentzian) loss on the log ratio
  squared,  ///< plain least squares on the log ratio
  off,      ///< the stage is not run (the pipeline as before it existed)
};

/// The body reflection the log-ratio stage may choose (model/body_reflection.h).
enum class BodyChoice {
  automatic,  ///< lambert, coated or shadowed, whichever predicts held-out rows better
  lambert,    ///< rho_d / pi
  coated,     ///< rho_d / pi weighted by a coat's Fresnel transmission at both ends
  shadowed,   ///< rho_d / pi falling where both directions are grazing
};

/// The log-ratio stage's Fresnel rise g_c - a_c (fit/shared_rise.h).
enum class RiseChannels {
  automatic,    ///< neutral unless F(0) per channel (with a shared rise) predicts clearly better
  shared,       ///< one rise for every channel (a coat's or a dielectric's Fresnel), a_c per channel
  per_channel,  ///< a rise of its own per channel
  neutral,      ///< one amplitude F(theta) for every channel: a dielectric's uncoloured highlight
};

/// A wavelength column that stays lobe-bright towards grazing while the others fall
/// (table/channel_artifact.h): left out of the fit, or fitted like any sample.
enum class InstrumentArtifacts {
  exclude,  ///< the column's samples are left out, and a note says where
  keep,     ///< every sample is fitted (the robust stage may still down-weight them)
};

/// Whether the log-ratio stage may find the instrument's response (model/measured_response.h):
/// the spot through which the peak was read.
enum class MeasuredResponseMode {
  automatic,  ///< the tilt; the spot in the chart the table's instrument has (its file names it)
  on,         ///< the tilt and the spot, both charts tried, whatever the instrument
  off,        ///< the values are the material's
};

/// How the fit reads a lens-imaging instrument's recorded outgoing directions
/// (model/measured_response.h to_true_direction).
enum class LensMode {
  automatic,   ///< through the lens's calibration where the file names an instrument whose lens is known,
               ///< another distortion where its rows ask for it (lens-imaging instruments only)
  fitted,      ///< the distortion the rows choose, from none, whatever the instrument
  recorded,    ///< as recorded: no distortion
};

/// Candidate range of the Fresnel reflectance at normal incidence R_s.
enum class FresnelRange { metal, dielectric, automatic };

/// Preset that sets grid resolutions, M, N and iteration caps together.
enum class Quality { draft, standard, high };

/// All options of fit_brdf(). A value of 0 in the integer/tolerance fields means "take it from
/// the quality preset" (see resolve_quality_preset()); the presets are documented in docs/fitting.md.
struct FitOptions {
  Quality quality = Quality::standard;
  int m_components = 0;          ///< M, components of u(theta) (or u(x)); 0 = preset
  int n_components = 0;          ///< N, components of v(phi) (or v(y)); 0 = preset
  MissingMode missing_mode = MissingMode::em;
  DensityForm density_form = DensityForm::elliptical;
  AmplitudeMode amplitude = AmplitudeMode::free;
  RiseExponent rise_exponent = RiseExponent::automatic;
  Isotropy isotropy = Isotropy::automatic;
  ProfileMode profile = ProfileMode::automatic;  ///< elliptical form only
  TailIndex tail_index = TailIndex::automatic;   ///< closed-form profile only
  NoiseWeighting noise_weighting = NoiseWeighting::automatic;  ///< GGX refinement only
  LogRatioStage log_ratio_stage = LogRatioStage::soft_l1;  ///< the robust log-ratio stage
  BodyChoice body = BodyChoice::automatic;  ///< the log-ratio stage's body reflection
  RiseChannels rise = RiseChannels::automatic;  ///< the log-ratio stage's Fresnel rise
  InstrumentArtifacts instrument_artifacts = InstrumentArtifacts::exclude;
  MeasuredResponseMode measured_response = MeasuredResponseMode::automatic;  ///< the log-ratio stage's
  LensMode lens = LensMode::automatic;  ///< the recorded directions (measured_response off: recorded)
  /// w_u, strength of the Dirichlet prior on u (eq. 19), as a fraction of the total mass of the
  /// observed distribution (d is normalised to unit mass before the EM), so 0.05 means the prior
  /// weighs as much as 5% of the data. Used by the `prior` and `both` missing-data modes.
  double prior_weight = 0.05;
  FresnelRange fresnel_range = FresnelRange::automatic;
  double phi_period = 6.283185307179586;  ///< 2 pi, or pi for half-turn-symmetric materials
  bool per_channel_lobe = false; ///< one lobe shape per channel instead of a shared one
  bool printed_appendix_update = false;  ///< reproduce the paper's typo (tests/benchmarks only)
  int theta_bins = 0;            ///< (theta_h) grid resolution; 0 = from the quality preset
  int phi_bins = 0;              ///< (phi_h) grid resolution; 0 = from the quality preset
  int max_outer_iterations = 0;  ///< 0 = from the quality preset
  int max_inner_iterations = 0;  ///< 0 = from the quality preset
  double tolerance = 0.0;        ///< relative change that stops the outer loop; 0 = preset

  /// Throws InvalidArgument naming the offending field.
  void validate() const;
};

/// Validates `options` and returns a copy where every "0 = from the preset" field holds the
/// value of its quality preset (draft / standard / high, documented in docs/fitting.md).
FitOptions resolve_quality_preset(const FitOptions& options);

// The printed names of the enumerations (math/enum_names.h generates to_string, parse_enum and
// enum_names from them), in documentation order: the order --help, api/openapi.yaml's enum
// lists and docs/fitting.md's option table show.
template <>
struct EnumNames<Quality> {
  static constexpr const char* noun = "quality";
  static constexpr EnumName<Quality> entries[] = {
      {Quality::draft, "draft"}, {Quality::standard, "standard"}, {Quality::high, "high"}};
};

template <>
struct EnumNames<MissingMode> {
  static constexpr const char* noun = "missing mode";
  static constexpr EnumName<MissingMode> entries[] = {
      {MissingMode::prior, "prior"}, {MissingMode::em, "em"}, {MissingMode::both, "both"}};
};

template <>
struct EnumNames<FresnelRange> {
  static constexpr const char* noun = "R_s range";
  static constexpr EnumName<FresnelRange> entries[] = {{FresnelRange::metal, "metal"},
                                                       {FresnelRange::dielectric, "dielectric"},
                                                       {FresnelRange::automatic, "auto"},
                                                       {FresnelRange::automatic, "automatic", true}};
};

template <>
struct EnumNames<DensityForm> {
  static constexpr const char* noun = "density form";
  // "slope_space" and "projected_disk" (the enumerators' own names) are accepted as aliases.
  static constexpr EnumName<DensityForm> entries[] = {
      {DensityForm::elliptical, "elliptical"},        {DensityForm::projected_disk, "disk"},
      {DensityForm::separable, "separable"},          {DensityForm::slope_space, "slope"},
      {DensityForm::slope_space, "slope_space", true}, {DensityForm::projected_disk, "projected_disk", true}};
};

template <>
struct EnumNames<AmplitudeMode> {
  static constexpr const char* noun = "amplitude";
  static constexpr EnumName<AmplitudeMode> entries[] = {{AmplitudeMode::free, "free"},
                                                        {AmplitudeMode::bounded, "bounded"},
                                                        {AmplitudeMode::schlick, "schlick"}};
};

template <>
struct EnumNames<RiseExponent> {
  static constexpr const char* noun = "rise exponent";
  static constexpr EnumName<RiseExponent> entries[] = {{RiseExponent::automatic, "auto"},
                                                       {RiseExponent::schlick, "5"},
                                                       {RiseExponent::linear, "1"},
                                                       {RiseExponent::automatic, "automatic", true}};
};

template <>
struct EnumNames<Isotropy> {
  static constexpr const char* noun = "isotropy";
  static constexpr EnumName<Isotropy> entries[] = {{Isotropy::automatic, "auto"},
                                                   {Isotropy::isotropic, "isotropic"},
                                                   {Isotropy::anisotropic, "anisotropic"},
                                                   {Isotropy::automatic, "automatic", true}};
};

template <>
struct EnumNames<ProfileShape> {
  static constexpr const char* noun = "profile shape";
  static constexpr EnumName<ProfileShape> entries[] = {{ProfileShape::mixture, "mixture"},
                                                       {ProfileShape::student_t, "student-t"}};
};

template <>
struct EnumNames<ProfileMode> {
  static constexpr const char* noun = "profile";
  static constexpr EnumName<ProfileMode> entries[] = {{ProfileMode::automatic, "auto"},
                                                      {ProfileMode::student_t, "student-t"},
                                                      {ProfileMode::mixture, "mixture"},
                                                      {ProfileMode::automatic, "automatic", true}};
};

template <>
struct EnumNames<TailIndex> {
  static constexpr const char* noun = "tail index";
  static constexpr EnumName<TailIndex> entries[] = {{TailIndex::automatic, "auto"},
                                                    {TailIndex::ggx, "ggx"},
                                                    {TailIndex::free, "free"},
                                                    {TailIndex::automatic, "automatic", true}};
};

template <>
struct EnumNames<NoiseWeighting> {
  static constexpr const char* noun = "noise weighting";
  static constexpr EnumName<NoiseWeighting> entries[] = {{NoiseWeighting::automatic, "auto"},
                                                         {NoiseWeighting::off, "off"},
                                                         {NoiseWeighting::automatic, "automatic", true}};
};

template <>
struct EnumNames<LogRatioStage> {
  static constexpr const char* noun = "log-ratio stage";
  static constexpr EnumName<LogRatioStage> entries[] = {{LogRatioStage::soft_l1, "soft-l1"},
                                                        {LogRatioStage::huber, "huber"},
                                                        {LogRatioStage::cauchy, "cauchy"},
                                                        {LogRatioStage::squared, "squared"},
                                                        {LogRatioStage::off, "off"}};
};

template <>
struct EnumNames<BodyChoice> {
  static constexpr const char* noun = "body";
  static constexpr EnumName<BodyChoice> entries[] = {{BodyChoice::automatic, "auto"},
                                                     {BodyChoice::lambert, "lambert"},
                                                     {BodyChoice::coated, "coated"},
                                                     {BodyChoice::shadowed, "shadowed"},
                                                     {BodyChoice::automatic, "automatic", true}};
};

template <>
struct EnumNames<RiseChannels> {
  static constexpr const char* noun = "rise";
  static constexpr EnumName<RiseChannels> entries[] = {{RiseChannels::automatic, "auto"},
                                                       {RiseChannels::neutral, "neutral"},
                                                       {RiseChannels::shared, "shared"},
                                                       {RiseChannels::per_channel, "per-channel"}};
};

template <>
struct EnumNames<InstrumentArtifacts> {
  static constexpr const char* noun = "instrument artifacts";
  static constexpr EnumName<InstrumentArtifacts> entries[] = {{InstrumentArtifacts::exclude, "exclude"},
                                                              {InstrumentArtifacts::keep, "keep"}};
};

template <>
struct EnumNames<MeasuredResponseMode> {
  static constexpr const char* noun = "measured response";
  static constexpr EnumName<MeasuredResponseMode> entries[] = {{MeasuredResponseMode::automatic, "auto"},
                                                               {MeasuredResponseMode::on, "on"},
                                                               {MeasuredResponseMode::off, "off"},
                                                               {MeasuredResponseMode::automatic, "automatic", true}};
};

template <>
struct EnumNames<LensMode> {
  static constexpr const char* noun = "lens";
  static constexpr EnumName<LensMode> entries[] = {{LensMode::automatic, "auto"},
                                                   {LensMode::fitted, "fit"},
                                                   {LensMode::recorded, "recorded"},
                                                   {LensMode::automatic, "automatic", true}};
};

}  // namespace brdfmap
