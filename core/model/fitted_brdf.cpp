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
  if (!(parameters.fresnel_exponent >= kMinRiseExponent && parameters.fresnel_exponent <= kMaxRiseExponent)) {
    throw InvalidArgument("FittedBrdf: fresnel_exponent must be in [" + std::to_string(kMinRiseExponent) + ", " +
                          std::to_string(kMaxRiseExponent) + "], got " + std::to_string(parameters.fresnel_exponent));
  }
  validate_body(parameters.body);
  lobes_.reserve(lobes);
  for (const DensityParameters& lobe : parameters.lobes) lobes_.emplace_back(lobe, resolution);
  for (int c = 0; c < 3; ++c) diffuse_[c] = parameters.rho_d[c] / kPi;
  if (shadowing_mode_ == ShadowingEvaluation::direct) {
    direct_nodes_ = hemisphere_quadrature(resolution.quadrature_theta, resolution.quadrature_phi);
  }
}

double FittedBrdf::density_value(int lobe, const Vec3& h) const {
  return shadowing_mode_ == ShadowingEvaluation::direct ? lobes_[lobe].density().evaluate(h)
                                                        : lobes_[lobe].density().evaluate_fast(h);
}

double FittedBrdf::shadowing_value(int lobe, const Vec3& k) const {
  const ShadowingTable& table = lobes_[lobe].shadowing();
  if (shadowing_mode_ == ShadowingEvaluation::table) return table.g(k);
  // Same floor as the table (see ShadowingTable::floor()).
  return std::max(ShadowingTable::direct_g(lobes_[lobe].density(), direct_nodes_, k), table.floor());
}

double FittedBrdf::lobe_factor(int lobe, const Vec3& k1, const Vec3& k2, const Vec3& h,
                               ViewShadowing& view) const {
  // A density without mass (all weights zero) has no specular lobe.
  if (!lobes_[lobe].has_mass()) return 0.0;
  const double p = density_value(lobe, h);
  // g1 and g2 are at least the (positive) floor, so a p that is zero, negative or NaN gives
  // a value the guard below sets to 0 anyway: skipping the g lookups changes nothing. Most
  // light and pixel pairs of a sharp lobe end here.
  if (!(p > 0.0)) return 0.0;
  const double g1 = shadowing_value(lobe, k1);
  if (!view.known[lobe]) {
    // <h.n> / (4 g(k2)): the part of the factor that depends on the view alone.
    view.scale[lobe] = lobes_[lobe].direction_factor(shadowing_value(lobe, k2));
    view.known[lobe] = true;
  }
  const double value = Lobe::factor(p, view.scale[lobe], g1);
  // Guard: a pathological density could still overflow; the BRDF must stay finite.
  return std::isfinite(value) && value > 0.0 ? value : 0.0;
}

template <typename Factor>
Rgb FittedBrdf::specular_from(const Vec3& k1, const Vec3& k2, Factor&& factor_of) const {
  Rgb out{0.0, 0.0, 0.0};
  if (k1.z <= 0.0 || k2.z <= 0.0) return out;
  const Vec3 sum = k1 + k2;
  const double length = sum.length();
  // k1 = -k2 cannot happen above the horizon; guard anyway against a zero half vector.
  if (length <= 0.0) return out;
  // sum.normalized() without computing the length a second time (the same arithmetic).
  const Vec3 h = sum * (1.0 / length);
  // k1 and k2 are unit vectors (the contract of BrdfFunction; the half vector above relies on
  // it too), so k1.h needs no normalisation of k1.
  const double cos_d = k1.dot(h);
  if (lobes_.size() == 1) {
    const double factor = factor_of(0, h);
    for (int c = 0; c < 3; ++c) {
      out[c] = factor * parameters_.amplitude(c, cos_d);
    }
  } else {
    for (int c = 0; c < 3; ++c) {
      out[c] = factor_of(c, h) * parameters_.amplitude(c, cos_d);
    }
  }
  return out;
}

template <typename Factor>
Rgb FittedBrdf::evaluate_from(const Vec3& k1, const Vec3& k2, Factor&& factor_of) const {
  Rgb out{0.0, 0.0, 0.0};
  if (k1.z <= 0.0 || k2.z <= 0.0) return out;
  const Rgb spec = specular_from(k1, k2, factor_of);
  // Lambert: the factor is exactly 1 and is not applied (older fits evaluate bit-identically).
  const bool lambert = parameters_.body.kind == BodyKind::lambert;
  const double body = lambert ? 1.0 : parameters_.body.factor(k1.z, k2.z);
  for (int c = 0; c < 3; ++c) {
    const double value = (lambert ? diffuse_[c] : diffuse_[c] * body) + spec[c];
    // Non-negativity and finiteness are part of the contract (BrdfFunction).
    out[c] = std::isfinite(value) && value > 0.0 ? value : 0.0;
  }
  return out;
}

Rgb FittedBrdf::specular_with(const Vec3& k1, const Vec3& k2, ViewShadowing& view) const {
  return specular_from(k1, k2, [&](int lobe, const Vec3& h) { return lobe_factor(lobe, k1, k2, h, view); });
}

Rgb FittedBrdf::evaluate_with(const Vec3& k1, const Vec3& k2, ViewShadowing& view) const {
  return evaluate_from(k1, k2, [&](int lobe, const Vec3& h) { return lobe_factor(lobe, k1, k2, h, view); });
}

void FittedBrdf::evaluate_indexed(const std::vector<Vec3>& k1s, const std::vector<int>& k1_of,
                                  const std::vector<Vec3>& k2s, const std::vector<int>& k2_of, Rgb* values) const {
  // Per lobe with mass: g(k1) of every k1s and <h.n> / (4 g(k2)) of every k2s, as lobe_factor
  // computes them.
  const std::size_t lobes = lobes_.size();
  std::vector<std::vector<double>> g1(lobes), scale2(lobes);
  for (std::size_t l = 0; l < lobes; ++l) {
    if (!lobes_[l].has_mass()) continue;
    const int lobe = static_cast<int>(l);
    g1[l].resize(k1s.size());
    for (std::size_t a = 0; a < k1s.size(); ++a) g1[l][a] = shadowing_value(lobe, k1s[a]);
    scale2[l].resize(k2s.size());
    for (std::size_t b = 0; b < k2s.size(); ++b) scale2[l][b] = lobes_[l].direction_factor(shadowing_value(lobe, k2s[b]));
  }
  for (std::size_t i = 0; i < k1_of.size(); ++i) {
    const std::size_t a = static_cast<std::size_t>(k1_of[i]), b = static_cast<std::size_t>(k2_of[i]);
    values[i] = evaluate_from(k1s[a], k2s[b], [&](int lobe, const Vec3& h) {
      // lobe_factor with g looked up.
      if (!lobes_[lobe].has_mass()) return 0.0;
      const double p = density_value(lobe, h);
      if (!(p > 0.0)) return 0.0;
      const double value = Lobe::factor(p, scale2[lobe][b], g1[lobe][a]);
      return std::isfinite(value) && value > 0.0 ? value : 0.0;
    });
  }
}

Rgb FittedBrdf::specular(const Vec3& k1, const Vec3& k2) const {
  ViewShadowing view;
  return specular_with(k1, k2, view);
}

std::optional<Rgb> FittedBrdf::evaluate(const Vec3& k1, const Vec3& k2) const {
  ViewShadowing view;
  return evaluate_with(k1, k2, view);
}

bool FittedBrdf::evaluate_view(const Vec3& k2, const Vec3* k1, std::size_t count,
                               Rgb* values) const {
  ViewShadowing view;
  for (std::size_t i = 0; i < count; ++i) values[i] = evaluate_with(k1[i], k2, view);
  return true;
}

}  // namespace brdfmap
