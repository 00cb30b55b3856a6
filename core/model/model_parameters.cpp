// Bit-for-bit identity of fitted parameters (model_parameters.h).
#include "model/model_parameters.h"

#include <cstring>

namespace brdfmap {

namespace {

// A field added to these structs must be compared below: the sizes catch one that is not.
static_assert(sizeof(MixtureParameters) == sizeof(std::vector<double>) + 3 * sizeof(double),
              "MixtureParameters changed: compare its new field in identical()");
static_assert(sizeof(BodyReflection) == 2 * sizeof(double), "BodyReflection changed: compare its new field in identical()");
static_assert(sizeof(MeasuredResponse) == 5 * sizeof(double), "MeasuredResponse changed: compare its new field in identical()");
static_assert(sizeof(DensityParameters) == 2 * sizeof(MixtureParameters) + 8 * sizeof(double),
              "DensityParameters changed: compare its new field in identical()");
static_assert(sizeof(FitParameters) == 10 * sizeof(double) + sizeof(BodyReflection) + sizeof(MeasuredResponse) +
                                           sizeof(std::vector<DensityParameters>),
              "FitParameters changed: compare its new field in identical()");

bool same_bits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }

bool same_bits(const Rgb& a, const Rgb& b) {
  return same_bits(a[0], b[0]) && same_bits(a[1], b[1]) && same_bits(a[2], b[2]);
}

bool identical(const MixtureParameters& a, const MixtureParameters& b) {
  if (a.weights.size() != b.weights.size()) return false;
  for (std::size_t k = 0; k < a.weights.size(); ++k) {
    if (!same_bits(a.weights[k], b.weights[k])) return false;
  }
  return same_bits(a.offset, b.offset) && same_bits(a.spacing, b.spacing) && same_bits(a.period, b.period);
}

bool identical(const DensityParameters& a, const DensityParameters& b) {
  return a.form == b.form && a.profile == b.profile && same_bits(a.rho_s, b.rho_s) && identical(a.u, b.u) &&
         identical(a.v, b.v) && same_bits(a.phi0, b.phi0) && same_bits(a.alpha_x, b.alpha_x) &&
         same_bits(a.alpha_y, b.alpha_y) && same_bits(a.profile_beta, b.profile_beta) &&
         same_bits(a.profile_nu, b.profile_nu);
}

}  // namespace

bool identical(const FitParameters& a, const FitParameters& b) {
  if (!same_bits(a.rho_d, b.rho_d) || !same_bits(a.fresnel_r0, b.fresnel_r0) ||
      !same_bits(a.fresnel_rise, b.fresnel_rise) || !same_bits(a.fresnel_exponent, b.fresnel_exponent)) {
    return false;
  }
  if (a.body.kind != b.body.kind || !same_bits(a.body.grazing, b.body.grazing)) return false;
  if (!same_bits(a.response.disk_sigma, b.response.disk_sigma) || a.response.chart != b.response.chart ||
      !same_bits(a.response.tilt_x, b.response.tilt_x) || !same_bits(a.response.tilt_y, b.response.tilt_y) ||
      !same_bits(a.response.distortion, b.response.distortion)) {
    return false;
  }
  if (a.lobes.size() != b.lobes.size()) return false;
  for (std::size_t l = 0; l < a.lobes.size(); ++l) {
    if (!identical(a.lobes[l], b.lobes[l])) return false;
  }
  return true;
}

}  // namespace brdfmap
