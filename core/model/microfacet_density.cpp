// p(h) in the separable, slope-space, projected-disk and elliptical forms.
#include "model/microfacet_density.h"

#include <cmath>
#include <string>

#include "math/errors.h"

namespace brdfmap {

namespace {

// Below this h.z the half vector is within ~0.06 degrees of the horizon: tan(theta) exceeds
// 1e3, the slope-space Jacobian 1/cos^3 overflows any sensible lobe, and no reflection
// configuration with both directions above the horizon needs it. p is taken as 0 there.
constexpr double kMinHalfVectorZ = 1e-3;

// The closed-form profile's lookup (evaluate_fast): nodes over zeta in [0, 1], the last few below
// 1 evaluated by the formula instead.
constexpr int kProfileNodes = 4096;
constexpr double kLastTabulatedZeta = 1.0 - 4.0 / (kProfileNodes - 1);

void check_mixture(const MixtureParameters& m, const char* name) {
  if (m.weights.empty()) throw InvalidArgument(std::string("density: ") + name + ".weights is empty");
  for (double w : m.weights) {
    if (!std::isfinite(w) || w < 0.0) {
      throw InvalidArgument(std::string("density: ") + name +
                            ".weights must be finite and non-negative");
    }
  }
  if (!std::isfinite(m.offset)) throw InvalidArgument(std::string("density: ") + name + ".offset is not finite");
  if (!std::isfinite(m.spacing) || m.spacing <= 0.0) {
    throw InvalidArgument(std::string("density: ") + name + ".spacing must be a positive number");
  }
  if (!std::isfinite(m.period) || m.period < 0.0) {
    throw InvalidArgument(std::string("density: ") + name + ".period must be >= 0");
  }
}

// The rotation by phi0 given by its cosine and sine: evaluate() takes them from the
// constructor instead of calling cos and sin for every half vector.
SlopeCoordinates rotated_slopes(const Vec3& h, double c, double s) {
  SlopeCoordinates out;
  out.x = (h.x * c + h.y * s) / h.z;
  out.y = (-h.x * s + h.y * c) / h.z;
  return out;
}

SlopeCoordinates rotated_disk(const Vec3& h, double c, double s) {
  return {h.x * c + h.y * s, -h.x * s + h.y * c};
}

}  // namespace

SlopeCoordinates slope_coordinates(const Vec3& h, double phi0) {
  return rotated_slopes(h, std::cos(phi0), std::sin(phi0));
}

SlopeCoordinates disk_coordinates(const Vec3& h, double phi0) {
  return rotated_disk(h, std::cos(phi0), std::sin(phi0));
}

ConstrainedGmm to_constrained_gmm(const MixtureParameters& mixture) {
  ConstrainedGmm gmm;
  gmm.weights = mixture.weights;
  gmm.offset = mixture.offset;
  gmm.spacing = mixture.spacing;
  gmm.period = mixture.period;
  return gmm;
}

// The mixture's lookup; an empty one for the closed-form profile, which reads neither mixture
// (building the two 4096-node tables was most of the cost of a closed-form density).
/// The lookup of u (`first`) or v. A trivial one where evaluate_fast never reads it: the closed
/// form's u (tabulated in the constructor instead), the elliptical form's v (it has no second
/// axis), and every mixture of a density evaluated exactly only.
static MixtureLookup lookup_of(const ConstrainedGmm& mixture, const DensityParameters& parameters, bool first,
                               DensityLookups lookups) {
  const bool elliptical = parameters.form == DensityForm::elliptical;
  if (lookups == DensityLookups::exact || (elliptical && (!first || parameters.profile == ProfileShape::student_t))) {
    return MixtureLookup([](double) { return 0.0; }, 0.0, 1.0, 2);
  }
  return MixtureLookup(mixture);
}

static const DensityParameters& checked(const DensityParameters& parameters) {
  check_mixture(parameters.u, "u");
  check_mixture(parameters.v, "v");
  if (!std::isfinite(parameters.rho_s) || parameters.rho_s < 0.0) {
    throw InvalidArgument("density: rho_s must be finite and non-negative");
  }
  if (!std::isfinite(parameters.phi0)) throw InvalidArgument("density: phi0 is not finite");
  if (parameters.form == DensityForm::elliptical &&
      (!std::isfinite(parameters.alpha_x) || !(parameters.alpha_x > 0.0) ||
       !std::isfinite(parameters.alpha_y) || !(parameters.alpha_y > 0.0))) {
    throw InvalidArgument("density: alpha_x and alpha_y must be positive numbers");
  }
  if (parameters.form == DensityForm::elliptical && parameters.profile == ProfileShape::student_t &&
      (!std::isfinite(parameters.profile_beta) || !(parameters.profile_beta > 0.0) ||
       !std::isfinite(parameters.profile_nu) || !(parameters.profile_nu > 0.0))) {
    throw InvalidArgument("density: profile_beta and profile_nu must be positive numbers");
  }
  return parameters;
}

MicrofacetDensity::MicrofacetDensity(const DensityParameters& parameters, DensityLookups lookups)
    : parameters_(checked(parameters)),
      u_(to_constrained_gmm(parameters.u)),
      v_(to_constrained_gmm(parameters.v)),
      u_lookup_(lookup_of(u_, parameters_, true, lookups)),
      v_lookup_(lookup_of(v_, parameters_, false, lookups)),
      cos_phi0_(std::cos(parameters_.phi0)),
      sin_phi0_(std::sin(parameters_.phi0)),
      exact_(lookups == DensityLookups::exact) {
  if (parameters_.form == DensityForm::elliptical) {
    cos_over_alpha_x_ = cos_phi0_ / parameters_.alpha_x;
    sin_over_alpha_x_ = sin_phi0_ / parameters_.alpha_x;
    cos_over_alpha_y_ = cos_phi0_ / parameters_.alpha_y;
    sin_over_alpha_y_ = sin_phi0_ / parameters_.alpha_y;
    elliptical_scale_ = parameters_.rho_s / (kPi * parameters_.alpha_x * parameters_.alpha_y);
    student_t_ = parameters_.profile == ProfileShape::student_t;
    ggx_ = is_ggx_profile(parameters_);
    if (student_t_ && !ggx_ && lookups == DensityLookups::tabulated) {
      // The closed form tabulated over zeta like a mixture, so evaluate_fast costs the same;
      // zeta above kLastTabulatedZeta (the last 4 node spacings below 1) is left to the formula
      // (a heavy tail, nu < 1/2, makes u grow without bound there).
      u_lookup_ = MixtureLookup([this](double zeta) { return zeta < kLastTabulatedZeta ? profile(zeta) : 0.0; },
                                0.0, 1.0, kProfileNodes);
    }
  }
}

double MicrofacetDensity::profile(double zeta) const {
  if (parameters_.form != DensityForm::elliptical) return 0.0;
  if (!student_t_) return u_.density(zeta);
  if (!(zeta < 1.0)) return 0.0;
  // 1 + s = (1 - zeta^2)^-2 (the inverse of elliptical_coordinate).
  const double one_minus = 1.0 - zeta * zeta;
  const double s = 1.0 / (one_minus * one_minus) - 1.0;
  return elliptical_profile_factor(s) * student_t_slopes(s, parameters_.profile_beta, parameters_.profile_nu);
}

bool MicrofacetDensity::isotropic() const {
  return parameters_.form == DensityForm::elliptical && parameters_.alpha_x == parameters_.alpha_y;
}

template <bool kFast, class U, class V>
double MicrofacetDensity::evaluate_with(const Vec3& h, const U& u, const V& v) const {
  if (h.z < kMinHalfVectorZ) return 0.0;
  const DensityParameters& p = parameters_;
  switch (p.form) {
    case DensityForm::separable: {
      const Spherical s = spherical_from_direction(h);
      const double phi = v_.period > 0.0 ? wrap_angle(s.phi, v_.period) : s.phi;
      return p.rho_s * u(s.theta) * v(phi);
    }
    case DensityForm::projected_disk: {
      const SlopeCoordinates xy = rotated_disk(h, cos_phi0_, sin_phi0_);
      return p.rho_s * u(xy.x) * v(xy.y);
    }
    case DensityForm::slope_space: {
      const SlopeCoordinates xy = rotated_slopes(h, cos_phi0_, sin_phi0_);
      return p.rho_s * u(xy.x) * v(xy.y) / (h.z * h.z * h.z);
    }
    case DensityForm::elliptical: {
      if constexpr (kFast) return elliptical_fast(h, u);
      const SlopeCoordinates xy = rotated_slopes(h, cos_phi0_, sin_phi0_);
      const double x = xy.x / p.alpha_x;
      const double y = xy.y / p.alpha_y;
      const double radius_squared = x * x + y * y;
      const double cos2 = h.z * h.z;
      if (student_t_) {
        return p.rho_s * student_t_slopes(radius_squared, p.profile_beta, p.profile_nu) /
               (kPi * p.alpha_x * p.alpha_y * cos2 * cos2);
      }
      return p.rho_s * u(elliptical_coordinate(radius_squared)) /
             (kPi * p.alpha_x * p.alpha_y * elliptical_profile_factor(radius_squared) * cos2 * cos2);
    }
  }
  return 0.0;
}

template <class U>
double MicrofacetDensity::elliptical_fast(const Vec3& h, const U& u) const {
  // The elliptical form above rearranged for the many-evaluation callers (the renderer, the
  // fitter's per-sample passes): with r = sqrt(1 + s),
  //   zeta = sqrt(1 - 1/r),  1 / ((1 + s)^(3/2) cos^4) = (1/r)^3 (1/h.z)^4,
  // so one square root of 1 + s serves both (the rotation, 1/alpha and 1/(pi a_x a_y) are
  // folded into constants). 1/r = h.z / sqrt(h.z^2 + s h.z^2) takes the slopes times h.z, so
  // the division 1/h.z is not on the way to zeta (the two run side by side). Same value up to
  // the last bits (tests/fit test_density_fast.cpp bounds the difference).
  const double inverse_z = 1.0 / h.z;
  const double x_z = h.x * cos_over_alpha_x_ + h.y * sin_over_alpha_x_;  // x h.z
  const double y_z = h.y * cos_over_alpha_y_ - h.x * sin_over_alpha_y_;  // y h.z
  const double s_z2 = x_z * x_z + y_z * y_z;                             // s h.z^2
  const double inverse_z2 = inverse_z * inverse_z;
  if (ggx_) {
    // (1 + beta s)^-2 / cos^4 = (h.z^2 + beta s h.z^2)^-2: exact, and cheaper than the lookup.
    const double inverse = 1.0 / (h.z * h.z + parameters_.profile_beta * s_z2);
    return elliptical_scale_ * inverse * inverse;
  }
  const double inverse_root = h.z / std::sqrt(h.z * h.z + s_z2);
  const double zeta = std::sqrt(1.0 - inverse_root);
  if (student_t_ && !(zeta < kLastTabulatedZeta)) {
    return elliptical_scale_ *
           student_t_slopes(s_z2 * inverse_z2, parameters_.profile_beta, parameters_.profile_nu) *
           (inverse_z2 * inverse_z2);
  }
  return elliptical_scale_ * u(zeta) * (inverse_root * inverse_root * inverse_root) * (inverse_z2 * inverse_z2);
}

double MicrofacetDensity::evaluate(const Vec3& h) const {
  return evaluate_with<false>(
      h, [this](double x) { return u_.density(x); }, [this](double y) { return v_.density(y); });
}

double MicrofacetDensity::evaluate_fast(const Vec3& h) const {
  return exact_ ? evaluate(h) : evaluate_with<true>(h, u_lookup_, v_lookup_);
}

}  // namespace brdfmap
