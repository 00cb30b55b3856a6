// FitOptions: validation, names of the enumerations and the quality presets.
#include "fit/fit_options.h"

#include <cmath>
#include <string>

#include "math/conventions.h"
#include "math/errors.h"

namespace brdfmap {

namespace {

void require(bool condition, const std::string& field, const std::string& expected) {
  if (!condition) throw InvalidArgument("fit option '" + field + "': expected " + expected);
}

/// Values one quality preset fills in.
struct Preset {
  int m_components;
  int n_components;
  int theta_bins;
  int phi_bins;
  int max_outer_iterations;
  int max_inner_iterations;
  double tolerance;
};

Preset preset_of(Quality quality) {
  switch (quality) {
    // Tolerances: a relative change of the predictions a tenth of the typical observed-sample
    // error (1-3 %) or less no longer changes any figure a user compares.
    case Quality::draft: return {12, 12, 48, 36, 3, 60, 3e-3};
    case Quality::standard: return {16, 16, 72, 64, 4, 120, 1e-3};
    case Quality::high: return {24, 24, 128, 96, 8, 400, 3e-4};
  }
  return {16, 16, 72, 64, 4, 120, 1e-3};
}

}  // namespace

void FitOptions::validate() const {
  require(m_components == 0 || (m_components >= 1 && m_components <= 256), "M",
          "an integer in [1, 256] (or 0 = preset)");
  require(n_components == 0 || (n_components >= 1 && n_components <= 256), "N",
          "an integer in [1, 256] (or 0 = preset)");
  require(std::isfinite(prior_weight) && prior_weight >= 0.0 && prior_weight <= 1000.0,
          "prior_weight", "a finite number in [0, 1000]");
  // The period must divide a full turn so the wrapped mixture is a function on the circle.
  const double turns = kTwoPi / phi_period;
  require(std::isfinite(phi_period) && phi_period > 0.0 && phi_period <= kTwoPi + 1e-9 &&
              std::fabs(turns - std::round(turns)) < 1e-6,
          "phi_period", "2 pi divided by a positive integer (radians), e.g. 6.2832 or 3.1416");
  require(theta_bins == 0 || (theta_bins >= 8 && theta_bins <= 2048), "theta_bins",
          "an integer in [8, 2048] (or 0 = preset)");
  require(phi_bins == 0 || (phi_bins >= 8 && phi_bins <= 2048), "phi_bins",
          "an integer in [8, 2048] (or 0 = preset)");
  require(max_outer_iterations >= 0 && max_outer_iterations <= 1000, "max_outer_iterations",
          "an integer in [1, 1000] (or 0 = preset)");
  require(max_inner_iterations >= 0 && max_inner_iterations <= 100000, "max_inner_iterations",
          "an integer in [1, 100000] (or 0 = preset)");
  require(std::isfinite(tolerance) && tolerance >= 0.0 && tolerance < 1.0, "tolerance",
          "a number in [0, 1) (0 = preset)");
  // Only the elliptical form has an exactly rotation-invariant member; the others cannot honour
  // an isotropic request, and silently fitting an anisotropic density would be a guess.
  // The paper's R_s grid is Schlick's form: its rise is (1 - k.h)^5 by definition.
  require(rise_exponent != RiseExponent::linear || amplitude != AmplitudeMode::schlick, "rise_exponent",
          "'auto' or '5' with amplitude schlick (Schlick's form has the exponent 5)");
  require(isotropy != Isotropy::isotropic || density_form == DensityForm::elliptical, "isotropy",
          "'auto' or 'anisotropic' with density " + std::string(to_string(density_form)) +
              " (an isotropic fit needs density elliptical)");
}

FitOptions resolve_quality_preset(const FitOptions& options) {
  options.validate();
  FitOptions resolved = options;
  const Preset preset = preset_of(options.quality);
  if (resolved.m_components == 0) resolved.m_components = preset.m_components;
  if (resolved.n_components == 0) resolved.n_components = preset.n_components;
  if (resolved.theta_bins == 0) resolved.theta_bins = preset.theta_bins;
  if (resolved.phi_bins == 0) resolved.phi_bins = preset.phi_bins;
  if (resolved.max_outer_iterations == 0) resolved.max_outer_iterations = preset.max_outer_iterations;
  if (resolved.max_inner_iterations == 0) resolved.max_inner_iterations = preset.max_inner_iterations;
  if (resolved.tolerance == 0.0) resolved.tolerance = preset.tolerance;
  return resolved;
}

const char* to_string(MissingMode mode) {
  switch (mode) {
    case MissingMode::prior: return "prior";
    case MissingMode::em: return "em";
    case MissingMode::both: return "both";
  }
  return "?";
}

const char* to_string(DensityForm form) {
  switch (form) {
    case DensityForm::separable: return "separable";
    case DensityForm::slope_space: return "slope";
    case DensityForm::projected_disk: return "disk";
    case DensityForm::elliptical: return "elliptical";
  }
  return "?";
}

const char* to_string(FresnelRange range) {
  switch (range) {
    case FresnelRange::metal: return "metal";
    case FresnelRange::dielectric: return "dielectric";
    case FresnelRange::automatic: return "auto";
  }
  return "?";
}

const char* to_string(Quality quality) {
  switch (quality) {
    case Quality::draft: return "draft";
    case Quality::standard: return "standard";
    case Quality::high: return "high";
  }
  return "?";
}

MissingMode parse_missing_mode(const std::string& text) {
  if (text == "prior") return MissingMode::prior;
  if (text == "em") return MissingMode::em;
  if (text == "both") return MissingMode::both;
  throw InvalidArgument("missing mode '" + text + "': expected one of prior, em, both");
}

DensityForm parse_density_form(const std::string& text) {
  if (text == "separable") return DensityForm::separable;
  // "slope_space" is accepted as an alias of the printed name "slope".
  if (text == "slope" || text == "slope_space") return DensityForm::slope_space;
  if (text == "disk" || text == "projected_disk") return DensityForm::projected_disk;
  if (text == "elliptical") return DensityForm::elliptical;
  throw InvalidArgument("density form '" + text +
                        "': expected one of elliptical, separable, slope, disk");
}

FresnelRange parse_fresnel_range(const std::string& text) {
  if (text == "metal") return FresnelRange::metal;
  if (text == "dielectric") return FresnelRange::dielectric;
  if (text == "auto" || text == "automatic") return FresnelRange::automatic;
  throw InvalidArgument("R_s range '" + text + "': expected one of metal, dielectric, auto");
}

const char* to_string(AmplitudeMode mode) {
  switch (mode) {
    case AmplitudeMode::free: return "free";
    case AmplitudeMode::bounded: return "bounded";
    case AmplitudeMode::schlick: return "schlick";
  }
  return "?";
}

const char* to_string(RiseExponent exponent) {
  switch (exponent) {
    case RiseExponent::automatic: return "auto";
    case RiseExponent::schlick: return "5";
    case RiseExponent::linear: return "1";
  }
  return "?";
}

RiseExponent parse_rise_exponent(const std::string& text) {
  if (text == "auto" || text == "automatic") return RiseExponent::automatic;
  if (text == "5") return RiseExponent::schlick;
  if (text == "1") return RiseExponent::linear;
  throw InvalidArgument("rise exponent '" + text + "': expected one of auto, 5, 1");
}

const char* to_string(Isotropy isotropy) {
  switch (isotropy) {
    case Isotropy::automatic: return "auto";
    case Isotropy::isotropic: return "isotropic";
    case Isotropy::anisotropic: return "anisotropic";
  }
  return "?";
}

AmplitudeMode parse_amplitude_mode(const std::string& text) {
  if (text == "free") return AmplitudeMode::free;
  if (text == "bounded") return AmplitudeMode::bounded;
  if (text == "schlick") return AmplitudeMode::schlick;
  throw InvalidArgument("amplitude '" + text + "': expected one of free, bounded, schlick");
}

Isotropy parse_isotropy(const std::string& text) {
  if (text == "auto" || text == "automatic") return Isotropy::automatic;
  if (text == "isotropic") return Isotropy::isotropic;
  if (text == "anisotropic") return Isotropy::anisotropic;
  throw InvalidArgument("isotropy '" + text + "': expected one of auto, isotropic, anisotropic");
}

const char* to_string(ProfileShape shape) {
  switch (shape) {
    case ProfileShape::mixture: return "mixture";
    case ProfileShape::student_t: return "student-t";
  }
  return "?";
}

const char* to_string(ProfileMode mode) {
  switch (mode) {
    case ProfileMode::automatic: return "auto";
    case ProfileMode::mixture: return "mixture";
    case ProfileMode::student_t: return "student-t";
  }
  return "?";
}

ProfileShape parse_profile_shape(const std::string& text) {
  if (text == "mixture") return ProfileShape::mixture;
  if (text == "student-t") return ProfileShape::student_t;
  throw InvalidArgument("profile shape '" + text + "': expected one of mixture, student-t");
}

const char* to_string(TailIndex tail) {
  switch (tail) {
    case TailIndex::automatic: return "auto";
    case TailIndex::ggx: return "ggx";
    case TailIndex::free: return "free";
  }
  return "?";
}

TailIndex parse_tail_index(const std::string& text) {
  if (text == "auto" || text == "automatic") return TailIndex::automatic;
  if (text == "ggx") return TailIndex::ggx;
  if (text == "free") return TailIndex::free;
  throw InvalidArgument("tail index '" + text + "': expected one of auto, ggx, free");
}

const char* to_string(NoiseWeighting weighting) {
  switch (weighting) {
    case NoiseWeighting::automatic: return "auto";
    case NoiseWeighting::off: return "off";
  }
  return "?";
}

NoiseWeighting parse_noise_weighting(const std::string& text) {
  if (text == "auto" || text == "automatic") return NoiseWeighting::automatic;
  if (text == "off") return NoiseWeighting::off;
  throw InvalidArgument("noise weighting '" + text + "': expected one of auto, off");
}

const char* to_string(LogRatioStage stage) {
  switch (stage) {
    case LogRatioStage::soft_l1: return "soft-l1";
    case LogRatioStage::huber: return "huber";
    case LogRatioStage::cauchy: return "cauchy";
    case LogRatioStage::squared: return "squared";
    case LogRatioStage::off: return "off";
  }
  return "?";
}

LogRatioStage parse_log_ratio_stage(const std::string& text) {
  if (text == "soft-l1") return LogRatioStage::soft_l1;
  if (text == "huber") return LogRatioStage::huber;
  if (text == "cauchy") return LogRatioStage::cauchy;
  if (text == "squared") return LogRatioStage::squared;
  if (text == "off") return LogRatioStage::off;
  throw InvalidArgument("log-ratio stage '" + text + "': expected one of soft-l1, huber, cauchy, squared, off");
}

const char* to_string(BodyChoice choice) {
  switch (choice) {
    case BodyChoice::automatic: return "auto";
    case BodyChoice::lambert: return "lambert";
    case BodyChoice::coated: return "coated";
  }
  return "?";
}

BodyChoice parse_body_choice(const std::string& text) {
  if (text == "auto" || text == "automatic") return BodyChoice::automatic;
  if (text == "lambert") return BodyChoice::lambert;
  if (text == "coated") return BodyChoice::coated;
  throw InvalidArgument("body '" + text + "': expected one of auto, lambert, coated");
}

ProfileMode parse_profile_mode(const std::string& text) {
  if (text == "auto" || text == "automatic") return ProfileMode::automatic;
  if (text == "mixture") return ProfileMode::mixture;
  if (text == "student-t") return ProfileMode::student_t;
  throw InvalidArgument("profile '" + text + "': expected one of auto, mixture, student-t");
}

Quality parse_quality(const std::string& text) {
  if (text == "draft") return Quality::draft;
  if (text == "standard") return Quality::standard;
  if (text == "high") return Quality::high;
  throw InvalidArgument("quality '" + text + "': expected one of draft, standard, high");
}

}  // namespace brdfmap
