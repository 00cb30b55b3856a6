// FittedBrdf: the fitted semi-parametric Ashikhmin-Shirley BRDF as a BrdfFunction
// (docs/method.md eq. 1 plus the Lambert term), per channel c:
//
//   f_c(k1, k2) = rho_d_c / pi * B(k1, k2) + p(h) <h.n> F_c(k1.h) / (4 g(k1) g(k2))
//
// with the body factor B = 1 (Lambert) or the coated term's T(cos theta_i) T(cos theta_o)
// (model/body_reflection.h), one density p shared by the channels (or one per channel) and the specular amplitude
// F_c(c) = fresnel_r0[c] + fresnel_rise[c] (1 - c)^n (Schlick's Fresnel when n = 5, rise = 1 - r0).
// The value does not change when p is scaled (scale invariance), so rho_s plays no role here.
#pragma once

#include <memory>
#include <optional>
#include <vector>

#include "model/model_parameters.h"
#include "math/quadrature.h"
#include "table/brdf_function.h"
#include "model/lobe.h"
#include "model/microfacet_density.h"
#include "model/shadowing_table.h"

namespace brdfmap {

/// How FittedBrdf obtains g(k).
enum class ShadowingEvaluation {
  table,   ///< g tabulated over (theta_k, phi_k), u and v tabulated (fast; the default)
  direct,  ///< quadrature on every call (slow; the reference for tests and benchmarks)
};

class FittedBrdf : public BrdfFunction {
 public:
  /// Builds the densities and their shadowing tables. Throws InvalidArgument when the
  /// parameters are malformed (lobe count not 1 or 3, invalid mixture, non-finite albedo).
  explicit FittedBrdf(const FitParameters& parameters,
                      ShadowingEvaluation shadowing = ShadowingEvaluation::table,
                      const ShadowingResolution& resolution = {});

  /// f_r per channel; zero when either direction is on or below the horizon. Never NaN/Inf,
  /// never std::nullopt (the model is defined everywhere). Thread-safe.
  std::optional<Rgb> evaluate(const Vec3& k1, const Vec3& k2) const override;
  /// The values of evaluate() with g(k2) computed once per lobe for all k1 (and not at all
  /// when p(h) vanishes for every k1). Always true.
  bool evaluate_view(const Vec3& k2, const Vec3* k1, std::size_t count,
                     Rgb* values) const override;

  /// evaluate() at the pairs (k1s[k1_of[i]], k2s[k2_of[i]]), i < k1_of.size() (k2_of as long),
  /// into values[i]: g of each lobe computed once per direction of k1s and of k2s (the same
  /// numbers: g is a function of the direction alone), for a caller whose pairs repeat their
  /// directions (a measured table's samples).
  void evaluate_indexed(const std::vector<Vec3>& k1s, const std::vector<int>& k1_of, const std::vector<Vec3>& k2s,
                        const std::vector<int>& k2_of, Rgb* values) const;
  /// The specular part only (without rho_d / pi).
  Rgb specular(const Vec3& k1, const Vec3& k2) const;

  const FitParameters& parameters() const { return parameters_; }
  /// Number of densities: 1 (shared lobe) or 3 (per channel).
  int lobe_count() const { return static_cast<int>(lobes_.size()); }
  const Lobe& lobe(int lobe) const { return lobes_[lobe]; }
  const MicrofacetDensity& density(int lobe) const { return lobes_[lobe].density(); }
  const ShadowingTable& shadowing(int lobe) const { return lobes_[lobe].shadowing(); }

 private:
  /// <h.n> / (4 g(k2)) per lobe for one view direction k2, each computed when a lobe first
  /// needs it.
  struct ViewShadowing {
    double scale[3] = {0.0, 0.0, 0.0};
    bool known[3] = {false, false, false};
  };

  /// g(k) of one lobe, from the table or by quadrature (with the table's floor).
  double shadowing_value(int lobe, const Vec3& k) const;
  double lobe_factor(int lobe, const Vec3& k1, const Vec3& k2, const Vec3& h,
                     ViewShadowing& view) const;
  Rgb specular_with(const Vec3& k1, const Vec3& k2, ViewShadowing& view) const;
  Rgb evaluate_with(const Vec3& k1, const Vec3& k2, ViewShadowing& view) const;
  /// specular_with and evaluate_with with K of lobe l from `factor_of(l, h)` (lobe_factor's, or
  /// from g looked up).
  template <typename Factor>
  Rgb specular_from(const Vec3& k1, const Vec3& k2, Factor&& factor_of) const;
  template <typename Factor>
  Rgb evaluate_from(const Vec3& k1, const Vec3& k2, Factor&& factor_of) const;

  FitParameters parameters_;
  Rgb diffuse_{0.0, 0.0, 0.0};  ///< rho_d / pi per channel, divided once
  ShadowingEvaluation shadowing_mode_;
  std::vector<Lobe> lobes_;
  std::vector<QuadratureNode> direct_nodes_;

  double density_value(int lobe, const Vec3& h) const;
};

}  // namespace brdfmap
