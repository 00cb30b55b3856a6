// Baseline 3 (issue 6): a parametric anisotropic GGX + Lambert BRDF fitted to the observed
// samples by nonlinear least squares (a Levenberg-Marquardt iteration written with Eigen).
//
//   f_c(k1, k2) = rho_d_c / pi + k_s_c * D(h) G1(k1) G1(k2) F(k1 . h) / (4 cos theta_i cos theta_o)
//   D(h)  = 1 / (pi alpha_x alpha_y (h_x^2 / alpha_x^2 + h_y^2 / alpha_y^2 + h_z^2)^2)
//   G1(k) = 2 / (1 + sqrt(1 + (alpha_x^2 k_x^2 + alpha_y^2 k_y^2) / k_z^2))   (uncorrelated Smith)
//   F(c)  = r0 + (1 - r0)(1 - c)^5                                           (Schlick)
//
// with (h_x, h_y) in a tangent frame rotated by tangent_angle about n. 10 parameters: rho_d (3),
// k_s (3), alpha_x, alpha_y, tangent_angle, r0. The optimiser works on unconstrained
// coordinates (log of the positive parameters, logit of r0), so every iterate is a valid BRDF.
//
// Residuals (GgxResidual): by default log(1 + f_hat cos theta_i) - log(1 + f cos theta_i), the
// log-of-cosine-weighted-value residual commonly used for measured BRDFs (Löw et al. 2012):
// it lets the tails and the diffuse floor count instead of only the specular peak. The
// alternative `cosine_weighted` residual (f_hat - f) cos theta_i is the plain L2 fit of the
// cosine-weighted values. Several deterministic initial guesses are each refined for a few
// iterations; the best is then iterated to convergence.
#pragma once

#include <string>

#include "table/brdf_function.h"
#include "table/brdf_table.h"

namespace brdfmap::bench {

/// Parameters of the baseline GGX + Lambert model (see the file comment).
struct GgxBaselineParameters {
  Rgb rho_d{0.0, 0.0, 0.0};     ///< diffuse albedo per channel (>= 0)
  Rgb k_s{1.0, 1.0, 1.0};       ///< specular scale per channel (>= 0)
  double alpha_x = 0.2;         ///< GGX roughness along the rotated tangent (> 0)
  double alpha_y = 0.2;         ///< GGX roughness along the rotated bitangent (> 0)
  double tangent_angle = 0.0;   ///< rotation of the tangent about n (radians)
  double r0 = 0.5;              ///< Schlick reflectance at normal incidence, in (0, 1)
};

/// Number of free parameters of the baseline model.
constexpr int kGgxBaselineParameterCount = 10;

/// The baseline model as a BrdfFunction.
class GgxBaselineBrdf final : public BrdfFunction {
 public:
  explicit GgxBaselineBrdf(const GgxBaselineParameters& parameters) : parameters_(parameters) {}
  /// Zero for directions on or below the horizon.
  std::optional<Rgb> evaluate(const Vec3& k1, const Vec3& k2) const override;
  const GgxBaselineParameters& parameters() const { return parameters_; }

 private:
  GgxBaselineParameters parameters_;
};

/// The specular shape S = D G1 G1 F / (4 cos theta_i cos theta_o) for unit k1, k2 (z > 0).
double ggx_specular_shape(const GgxBaselineParameters& parameters, const Vec3& k1, const Vec3& k2);

/// Which residual the least-squares fit minimises.
enum class GgxResidual { log_cosine, cosine_weighted };

/// Options of fit_ggx_baseline. Defaults are the ones the benchmark suite uses.
struct GgxFitOptions {
  GgxResidual residual = GgxResidual::log_cosine;
  int start_iterations = 12;   ///< LM iterations spent on each initial guess
  int max_iterations = 150;    ///< LM iterations for the best guess
  double tolerance = 1e-10;    ///< stop when the relative cost decrease is below this
};

/// Outcome of fit_ggx_baseline.
struct GgxFitResult {
  GgxBaselineParameters parameters;
  double cost = 0.0;          ///< final sum of squared residuals / 2
  int iterations = 0;         ///< LM iterations in total (all starts)
  int best_start = 0;         ///< index of the initial guess that won
};

/// Fits the baseline to the observed samples of `table` (missing ones are ignored).
/// Throws InvalidArgument when the table has no observed sample.
GgxFitResult fit_ggx_baseline(const BrdfTable& table, const GgxFitOptions& options = {});

const char* to_string(GgxResidual residual);

}  // namespace brdfmap::bench
