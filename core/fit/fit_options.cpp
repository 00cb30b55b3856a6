// FitOptions: validation and the quality presets.
#include "fit/fit_options.h"

#include <string>

#include "fit/fit_option_table.h"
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
  // Every range is a row of the option table (fit_option_table.cpp): the same rows the CLI's
  // --help, the HTTP query, fit.json and the tests against the API description read.
  for (const FitOptionRow& row : fit_option_table()) check_fit_option_range(row, *this);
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

}  // namespace brdfmap
