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

json density_json(const MicrofacetDensity& density) {
  if (density.parameters().form == DensityForm::elliptical) {
    json values = json::array();
    for (int j = 0; j < kViewerProfileSamples; ++j) {
      const double zeta = static_cast<double>(j) / (kViewerProfileSamples - 1);
      values.push_back(finite(density.profile(zeta)));
    }
    return {{"kind", "profile"}, {"samples", kViewerProfileSamples}, {"values", values}};
  }
  json values = json::array();
  for (int i = 0; i < kViewerGridTheta; ++i) {
    const double t = static_cast<double>(i) / (kViewerGridTheta - 1);
    const double theta = kHalfPi * t * t;
    for (int j = 0; j < kViewerGridPhi; ++j) {
      const double phi = kTwoPi * j / kViewerGridPhi;
      values.push_back(finite(density.evaluate(direction_from_spherical(theta, phi))));
    }
  }
  return {{"kind", "grid"},
          {"theta_nodes", kViewerGridTheta},
          {"phi_nodes", kViewerGridPhi},
          {"values", values}};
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
          {"lobes", lobes}};
}

}  // namespace brdfmap
