// The fits the BRDF Explorer tests cover: each density form, both elliptical profiles,
// isotropic and anisotropic shadowing tables, one shared lobe and one per channel. Shared by
// the tests and by the generator of the shaders compiled as C++ (brdf_explorer_fixtures.cpp).
#pragma once

#include <string>
#include <vector>

#include "export_test_support.h"
#include "math/conventions.h"

namespace brdfmap::test {

inline DensityParameters student_t_lobe() {
  DensityParameters lobe = elliptical_lobe(0.3, 0.1, 0.4);
  lobe.profile = ProfileShape::student_t;
  lobe.profile_beta = 1.3;
  lobe.profile_nu = 2.5;
  return lobe;
}

inline DensityParameters disk_lobe() {
  DensityParameters lobe;
  lobe.form = DensityForm::projected_disk;
  lobe.rho_s = 0.7;
  lobe.phi0 = 0.2;
  lobe.u = {{0.1, 0.3, 0.5, 0.3, 0.1}, -0.6, 0.2, 0.0};
  lobe.v = {{0.2, 0.6, 0.2}, -0.4, 0.2, 0.0};
  return lobe;
}

inline DensityParameters separable_lobe() {
  DensityParameters lobe;
  lobe.form = DensityForm::separable;
  lobe.u = {{0.5, 0.3, 0.2}, -0.1, 0.1, 0.0};
  lobe.v = {{0.4, 0.3, 0.3}, 0.0, 2.0, kTwoPi};
  return lobe;
}

inline DensityParameters slope_lobe() {
  DensityParameters lobe;
  lobe.form = DensityForm::slope_space;
  lobe.phi0 = -0.3;
  lobe.u = {{0.2, 0.6, 0.2}, -0.3, 0.15, 0.0};
  lobe.v = {{0.3, 0.4, 0.3}, -0.2, 0.1, 0.0};
  return lobe;
}

struct NamedFit {
  std::string name;
  FitParameters parameters;
};

/// The fits, by name.
inline std::vector<NamedFit> brdf_explorer_fits() {
  const Rgb rho_d{0.2, 0.15, 0.1}, r0{0.9, 0.6, 0.5};
  std::vector<NamedFit> out;
  out.push_back({"elliptical_student_t", model_with(student_t_lobe(), rho_d, r0)});
  out.push_back({"elliptical_mixture", model_with(elliptical_lobe(0.25, 0.12, 0.3), rho_d, r0)});
  out.push_back({"elliptical_isotropic", model_with(ggx_profile_lobe(0.2, 0.2, 0.0), rho_d, r0)});
  out.push_back({"disk", model_with(disk_lobe(), rho_d, r0)});
  out.push_back({"separable", model_with(separable_lobe(), rho_d, r0)});
  out.push_back({"slope", model_with(slope_lobe(), rho_d, r0)});
  FitParameters per_channel = model_with(student_t_lobe(), rho_d, r0);
  per_channel.lobes = {student_t_lobe(), elliptical_lobe(0.2, 0.2, 0.0), disk_lobe()};
  per_channel.fresnel_rise = {0.1, 0.3, 0.5};
  out.push_back({"per_channel", per_channel});
  // The linear rise, F = a c (b = -a, n = 1), as the fitter gives a Ward-like lobe.
  FitParameters linear = model_with(student_t_lobe(), rho_d, r0);
  for (int c = 0; c < 3; ++c) linear.fresnel_rise[c] = -r0[c];
  linear.fresnel_exponent = kLinearRiseExponent;
  out.push_back({"linear_rise", linear});
  // The coated body of the log-ratio stage: rho_d / pi (1 - s (1 - cos)^5) at both ends.
  FitParameters coated = model_with(ggx_profile_lobe(0.1, 0.1, 0.0), rho_d, r0);
  coated.body = {BodyKind::coated, 0.8};
  out.push_back({"coated_body", coated});
  // The shadowed body: rho_d / pi (1 - s (1 - cos theta_i) (1 - cos theta_o)).
  FitParameters shadowed = model_with(ggx_profile_lobe(0.1, 0.1, 0.0), rho_d, r0);
  shadowed.body = {BodyKind::shadowed, 0.6};
  out.push_back({"shadowed_body", shadowed});
  return out;
}

}  // namespace brdfmap::test
