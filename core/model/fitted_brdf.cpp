// Evaluation of the fitted Ashikhmin-Shirley BRDF.
#include "model/fitted_brdf.h"

#include <algorithm>
#include <cmath>
#include <string>

#include "math/errors.h"

namespace brdfmap {

FittedBrdf::FittedBrdf(const FitParameters& parameters, ShadowingEvaluation shadowing,
                       const ShadowingResolution& resolution)
    : parameters_(parameters), shadowing_mode_(shadowing) {
  const std::size_t lobes = parameters.lobes.size();
  if (lobes != 1 && lobes != 3) {
    throw InvalidArgument("FittedBrdf: expected 1 or 3 lobes, got " + std::to_string(lobes));
  }
  for (int c = 0; c < 3; ++c) {
    if (!std::isfinite(parameters.rho_d[c]) || !std::isfinite(parameters.fresnel_r0[c]) ||
        !std::isfinite(parameters.fresnel_rise[c])) {
      throw InvalidArgument("FittedBrdf: rho_d, fresnel_r0 and fresnel_rise must be finite");
    }
  }
  for (const DensityParameters& lobe : parameters.lobes) {
    densities_.emplace_back(lobe);
    tables_.emplace_back(densities_.back(), resolution);
  }
  if (shadowing_mode_ == ShadowingEvaluation::direct) {
    direct_nodes_ = hemisphere_quadrature(resolution.quadrature_theta, resolution.quadrature_phi);
  }
}

double FittedBrdf::density_value(int lobe, const Vec3& h) const {
  return shadowing_mode_ == ShadowingEvaluation::direct ? densities_[lobe].evaluate(h)
                                                        : densities_[lobe].evaluate_fast(h);
}

double FittedBrdf::lobe_factor(int lobe, const Vec3& k1, const Vec3& k2, const Vec3& h) const {
  const ShadowingTable& table = tables_[lobe];
  const double mean_cosine = table.mean_cosine();
  // A density without mass (all weights zero) has no specular lobe.
  if (!(mean_cosine > 0.0)) return 0.0;
  double g1 = 0.0;
  double g2 = 0.0;
  if (shadowing_mode_ == ShadowingEvaluation::table) {
    g1 = table.g(k1);
    g2 = table.g(k2);
  } else {
    // Same floor as the table (see ShadowingTable::floor()).
    g1 = std::max(ShadowingTable::direct_g(densities_[lobe], direct_nodes_, k1), table.floor());
    g2 = std::max(ShadowingTable::direct_g(densities_[lobe], direct_nodes_, k2), table.floor());
  }
  const double p = density_value(lobe, h);
  const double value = p * mean_cosine / (4.0 * g1 * g2);
  // Guard: a pathological density could still overflow; the BRDF must stay finite.
  return std::isfinite(value) && value > 0.0 ? value : 0.0;
}

Rgb FittedBrdf::specular(const Vec3& k1, const Vec3& k2) const {
  Rgb out{0.0, 0.0, 0.0};
  if (k1.z <= 0.0 || k2.z <= 0.0) return out;
  const Vec3 sum = k1 + k2;
  // k1 = -k2 cannot happen above the horizon; guard anyway against a zero half vector.
  if (sum.length() <= 0.0) return out;
  const Vec3 h = sum.normalized();
  const double cos_d = k1.normalized().dot(h);
  if (densities_.size() == 1) {
    const double factor = lobe_factor(0, k1, k2, h);
    for (int c = 0; c < 3; ++c) {
      out[c] = factor * parameters_.amplitude(c, cos_d);
    }
  } else {
    for (int c = 0; c < 3; ++c) {
      out[c] = lobe_factor(c, k1, k2, h) * parameters_.amplitude(c, cos_d);
    }
  }
  return out;
}

std::optional<Rgb> FittedBrdf::evaluate(const Vec3& k1, const Vec3& k2) const {
  Rgb out{0.0, 0.0, 0.0};
  if (k1.z <= 0.0 || k2.z <= 0.0) return out;
  const Rgb spec = specular(k1, k2);
  for (int c = 0; c < 3; ++c) {
    const double value = parameters_.rho_d[c] / kPi + spec[c];
    // Non-negativity and finiteness are part of the contract (BrdfFunction).
    out[c] = std::isfinite(value) && value > 0.0 ? value : 0.0;
  }
  return out;
}

}  // namespace brdfmap
