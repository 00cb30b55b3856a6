#include "json/viewer_model.h"

#include <cmath>

#include "fit/fit_options.h"
#include "math/conventions.h"
#include "model/fitted_brdf.h"

namespace brdfmap {
namespace {

using nlohmann::json;

/// The horizon guard of MicrofacetDensity::evaluate (model/microfacet_density.cpp).
constexpr double kMinHalfVectorZ = 1e-3;

json rgb_json(const Rgb& value) { return json::array({value[0], value[1], value[2]}); }

/// A finite double for the document (non-finite samples cannot occur for a valid density,
/// but JSON has no NaN: 0 is what FittedBrdf's guards make of them).
double finite(double value) { return std::isfinite(value) ? value : 0.0; }

/// One factor of a product density sampled on [lo, hi]: the mixture's support (means +- 9
/// standard deviations) or, when wrapped, one period [0, period].
json factor_json(const ConstrainedGmm& mixture) {
  const bool periodic = mixture.period > 0.0;
  const int count = static_cast<int>(mixture.weights.size());
  const double lo = periodic ? 0.0 : mixture.offset + mixture.spacing * (1 - 9);
  const double hi = periodic ? mixture.period : mixture.offset + mixture.spacing * (count + 9);
  json values = json::array();
  for (int j = 0; j < kViewerFactorSamples; ++j) {
    values.push_back(finite(mixture.density(lo + (hi - lo) * j / (kViewerFactorSamples - 1))));
  }
  return {{"lo", lo}, {"hi", hi}, {"period", mixture.period}, {"values", values}};
}

json density_json(const MicrofacetDensity& density) {
  const DensityForm form = density.parameters().form;
  if (form == DensityForm::elliptical) {
    json values = json::array();
    for (int j = 0; j < kViewerProfileSamples; ++j) {
      const double zeta = static_cast<double>(j) / (kViewerProfileSamples - 1);
      values.push_back(finite(density.profile(zeta)));
    }
    return {{"kind", "profile"}, {"samples", kViewerProfileSamples}, {"values", values}};
  }
  const char* coordinates = form == DensityForm::separable        ? "angles"
                            : form == DensityForm::projected_disk ? "disk"
                                                                  : "slope";
  return {{"kind", "product"},
          {"coordinates", coordinates},
          {"samples", kViewerFactorSamples},
          {"u", factor_json(density.u())},
          {"v", factor_json(density.v())}};
}

json shadowing_json(const ShadowingTable& table) {
  const ShadowingResolution resolution;
  json values = json::array();
  for (int i = 0; i < resolution.table_theta; ++i) {
    const double x = 1.0 - static_cast<double>(i) / (resolution.table_theta - 1);
    const double theta = kHalfPi * (1.0 - x * x);
    for (int j = 0; j < resolution.table_phi; ++j) {
      values.push_back(finite(table.g_at(theta, kTwoPi * j / resolution.table_phi)));
    }
  }
  return {{"theta_nodes", resolution.table_theta},
          {"phi_nodes", resolution.table_phi},
          {"floor", table.floor()},
          {"values", values}};
}

}  // namespace

json viewer_model_json(const FittedBrdf& brdf) {
  const FitParameters& parameters = brdf.parameters();
  json lobes = json::array();
  for (int lobe = 0; lobe < brdf.lobe_count(); ++lobe) {
    const MicrofacetDensity& density = brdf.density(lobe);
    const DensityParameters& p = density.parameters();
    lobes.push_back({{"form", to_string(p.form)},
                     {"rho_s", p.rho_s},
                     {"phi0", p.phi0},
                     {"alpha_x", p.alpha_x},
                     {"alpha_y", p.alpha_y},
                     {"mean_cosine", brdf.shadowing(lobe).mean_cosine()},
                     {"min_half_vector_z", kMinHalfVectorZ},
                     {"density", density_json(density)},
                     {"shadowing", shadowing_json(brdf.shadowing(lobe))}});
  }
  return {{"schema", "brdfmap.viewer-model/1"},
          {"rho_d", rgb_json(parameters.rho_d)},
          {"fresnel_r0", rgb_json(parameters.fresnel_r0)},
          {"fresnel_rise", rgb_json(parameters.fresnel_rise)},
          {"fresnel_exponent", parameters.fresnel_exponent},
          {"body", {{"kind", to_string(parameters.body.kind)}, {"grazing", parameters.body.grazing}}},
          {"lobes", lobes}};
}

}  // namespace brdfmap
