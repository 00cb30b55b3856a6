// Options of the MAP-EM fit (docs/method.md section 2). Every field has a documented default;
// `validate()` throws InvalidArgument naming the field when a value is out of range.
#pragma once

#include <string>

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
  free,     ///< a_c >= 0, a_c + b_c >= 0 (F >= 0 at every angle), least squares (the default)
  bounded,  ///< as free, with a_c <= 1 and a_c + b_c <= 1 (F never above 1: energy conserving)
  schlick,  ///< the paper: b_c = 1 - a_c, a_c = R_s from the candidate grid (docs/method.md eq. 3)
};

/// The exponent n of the amplitude's rise term (1 - k.h)^n (model/model_parameters.h).
enum class RiseExponent {
  /// Once the amplitude dims towards grazing (some b_c < 0) the closed-form profile tries both
  /// and keeps n = 1 only when it fits the observed samples clearly better (closed_form_fit.h,
  /// kLinearRiseTolerance); otherwise, and for the mixture profile, n = 5. The default. Name
  /// "auto".
  automatic,
  schlick,  ///< n = 5, Schlick's Fresnel rise. Name "5".
  linear,   ///< n = 1 (with amplitude free or bounded only). Name "1".
};

/// Whether the fitted density may differ between azimuths.
enum class Isotropy {
  automatic,    ///< decided from the data (single-phi_i tables are isotropic)
  isotropic,    ///< rotation invariant about the normal
  anisotropic,  ///< the density's axes and widths are fitted
};


/// Which profile the elliptical form fits.
enum class ProfileMode {
  /// Both; the closed form is kept unless the mixture reproduces the observed samples clearly
  /// better (fitter.cpp, kProfileTolerance). The default.
  automatic,
  mixture,    ///< the mixture only
  student_t,  ///< the closed form only
};

/// The closed-form profile's tail index nu (fit/ggx_refinement.h).
enum class TailIndex {
  /// The lobe is refined as GGX (nu = 1) and kept so unless its weighted squared error is more
  /// than kGgxTolerance (fitter.cpp) above the free nu's. The default. Name "auto".
  automatic,
  ggx,   ///< nu = 1: GGX with Smith masking whenever the refinement is admissible. Name "ggx".
  free,  ///< nu as the closed form fitted it. Name "free".
};

/// The GGX refinement's weighting of noisy samples (fit/noise_model.h).
enum class NoiseWeighting {
  /// When the kept GGX fit leaves residuals above rounding, the noise var = sigma_a^2 +
  /// sigma_r^2 f^2 is estimated from them and the lobe refitted with cos^2 theta_i / var as
  /// each sample's weight. The default. Name "auto".
  automatic,
  off,  ///< the weight is cos^2 theta_i alone. Name "off".
};

/// The robust log-ratio stage (fit/real_data_refinement.h): its loss, or off.
enum class LogRatioStage {
  soft_l1,  ///< the default: soft-l1 on the log ratio. Name "soft-l1".
  huber,    ///< Name "huber".
  cauchy,   ///< Name "cauchy".
  squared,  ///< plain least squares on the log ratio. Name "squared".
  off,      ///< the stage is not run (the pipeline as before it existed). Name "off".
};

/// The body reflection the log-ratio stage may choose (model/body_reflection.h).
enum class BodyChoice {
  automatic,  ///< lambert or coated, whichever predicts held-out rows better. Name "auto".
  lambert,    ///< Name "lambert".
  coated,     ///< Name "coated".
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

const char* to_string(MissingMode mode);
const char* to_string(DensityForm form);
const char* to_string(FresnelRange range);
const char* to_string(Quality quality);
const char* to_string(AmplitudeMode mode);
const char* to_string(Isotropy isotropy);
const char* to_string(RiseExponent exponent);  ///< "auto", "5", "1"
const char* to_string(ProfileShape shape);  ///< "mixture", "student-t"
const char* to_string(ProfileMode mode);    ///< "auto", "mixture", "student-t"
const char* to_string(TailIndex tail);      ///< "auto", "ggx", "free"
const char* to_string(NoiseWeighting weighting);  ///< "auto", "off"
const char* to_string(LogRatioStage stage);  ///< "soft-l1", "huber", "cauchy", "squared", "off"
const char* to_string(BodyChoice choice);    ///< "auto", "lambert", "coated"
/// Parse the names printed by to_string(); throw InvalidArgument listing the accepted names.
MissingMode parse_missing_mode(const std::string& text);
DensityForm parse_density_form(const std::string& text);
FresnelRange parse_fresnel_range(const std::string& text);  ///< "metal", "dielectric", "auto"
Quality parse_quality(const std::string& text);
AmplitudeMode parse_amplitude_mode(const std::string& text);  ///< "free", "bounded", "schlick"
RiseExponent parse_rise_exponent(const std::string& text);  ///< "auto", "5", "1"
Isotropy parse_isotropy(const std::string& text);  ///< "auto", "isotropic", "anisotropic"
ProfileShape parse_profile_shape(const std::string& text);  ///< "mixture", "student-t"
ProfileMode parse_profile_mode(const std::string& text);    ///< "auto", "mixture", "student-t"
TailIndex parse_tail_index(const std::string& text);        ///< "auto", "ggx", "free"
NoiseWeighting parse_noise_weighting(const std::string& text);  ///< "auto", "off"
LogRatioStage parse_log_ratio_stage(const std::string& text);
BodyChoice parse_body_choice(const std::string& text);  ///< "auto", "lambert", "coated"


}  // namespace brdfmap
