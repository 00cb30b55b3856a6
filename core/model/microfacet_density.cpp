// p(h) in the separable and the slope-space forms.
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

}  // namespace

SlopeCoordinates slope_coordinates(const Vec3& h, double phi0) {
  const double c = std::cos(phi0);
  const double s = std::sin(phi0);
  SlopeCoordinates out;
  out.x = (h.x * c + h.y * s) / h.z;
  out.y = (-h.x * s + h.y * c) / h.z;
  return out;
}

SlopeCoordinates disk_coordinates(const Vec3& h, double phi0) {
  const double c = std::cos(phi0);
  const double s = std::sin(phi0);
  return {h.x * c + h.y * s, -h.x * s + h.y * c};
}

ConstrainedGmm to_constrained_gmm(const MixtureParameters& mixture) {
  ConstrainedGmm gmm;
  gmm.weights = mixture.weights;
  gmm.offset = mixture.offset;
  gmm.spacing = mixture.spacing;
  gmm.period = mixture.period;
  return gmm;
}

MicrofacetDensity::MicrofacetDensity(const DensityParameters& parameters)
    : parameters_(parameters) {
  check_mixture(parameters.u, "u");
  check_mixture(parameters.v, "v");
  if (!std::isfinite(parameters.rho_s) || parameters.rho_s < 0.0) {
    throw InvalidArgument("density: rho_s must be finite and non-negative");
  }
  if (!std::isfinite(parameters.phi0)) throw InvalidArgument("density: phi0 is not finite");
  u_ = to_constrained_gmm(parameters.u);
  v_ = to_constrained_gmm(parameters.v);
}

double MicrofacetDensity::evaluate(const Vec3& h) const {
  if (h.z < kMinHalfVectorZ) return 0.0;
  if (parameters_.form == DensityForm::separable) {
    const Spherical s = spherical_from_direction(h);
    const double phi = v_.period > 0.0 ? wrap_angle(s.phi, v_.period) : s.phi;
    return parameters_.rho_s * u_.density(s.theta) * v_.density(phi);
  }
  if (parameters_.form == DensityForm::projected_disk) {
    const SlopeCoordinates xy = disk_coordinates(h, parameters_.phi0);
    return parameters_.rho_s * u_.density(xy.x) * v_.density(xy.y);
  }
  const SlopeCoordinates xy = slope_coordinates(h, parameters_.phi0);
  const double cos3 = h.z * h.z * h.z;
  return parameters_.rho_s * u_.density(xy.x) * v_.density(xy.y) / cos3;
}

}  // namespace brdfmap
