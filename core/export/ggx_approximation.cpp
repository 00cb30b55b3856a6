#include "export/ggx_approximation.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <functional>
#include <limits>
#include <vector>

#include "formats/merl_format.h"
#include "math/errors.h"
#include "model/model_parameters.h"

namespace brdfmap {
namespace {

/// One direction pair of the grid with its weight cos theta_i cos theta_o dw_i dw_o and the
/// reconstruction's value there.
struct WeightedPair {
  Vec3 k1, k2;
  double weight = 0.0;
  Rgb reference{0.0, 0.0, 0.0};
};

std::vector<WeightedPair> pair_grid(const FittedBrdf& brdf, const ApproximationGrid& grid) {
  if (grid.theta_h < 2 || grid.phi_h < 1 || grid.theta_d < 2 || grid.phi_d < 1) {
    throw InvalidArgument("approximation grid: theta_h, theta_d >= 2 and phi_h, phi_d >= 1");
  }
  std::vector<WeightedPair> pairs;
  const double d_phi_h = kTwoPi / grid.phi_h;
  const double d_theta_d = kHalfPi / grid.theta_d;
  const double d_phi_d = kPi / grid.phi_d;
  for (int i = 0; i < grid.theta_h; ++i) {
    const double t = (i + 0.5) / grid.theta_h;
    const double theta_h = kHalfPi * t * t;
    // dw_h = sin theta_h dtheta_h dphi_h, dtheta_h = pi t dt on the graded grid.
    const double dw_h = std::sin(theta_h) * kPi * t / grid.theta_h * d_phi_h;
    for (int j = 0; j < grid.phi_h; ++j) {
      const double phi_h = (j + 0.5) * d_phi_h;
      for (int k = 0; k < grid.theta_d; ++k) {
        const double theta_d = (k + 0.5) * d_theta_d;
        // dw_i dw_o = 4 cos theta_d dw_h dw_d (the half/difference Jacobian); phi_d covers
        // [0, pi) only, the other half being the same pairs swapped.
        const double dw_d = std::sin(theta_d) * d_theta_d * d_phi_d;
        for (int l = 0; l < grid.phi_d; ++l) {
          const double phi_d = (l + 0.5) * d_phi_d;
          WeightedPair pair;
          directions_from_half_difference(theta_h, phi_h, theta_d, phi_d, pair.k1, pair.k2);
          if (pair.k1.z <= 0.0 || pair.k2.z <= 0.0) continue;
          pair.weight = pair.k1.z * pair.k2.z * 4.0 * std::cos(theta_d) * dw_h * dw_d;
          pairs.push_back(pair);
        }
      }
    }
  }
  for (WeightedPair& pair : pairs) pair.reference = *brdf.evaluate(pair.k1, pair.k2);
  return pairs;
}

/// Minimises E(a, b) = c0 - 2 (a v1 + b v2) + [a b] M [a b]^T over [0, 1]^2; returns E.
double box_least_squares(double m11, double m12, double m22, double v1, double v2, double c0,
                         double& a, double& b) {
  auto energy = [&](double x, double y) {
    return c0 - 2.0 * (x * v1 + y * v2) + m11 * x * x + 2.0 * m12 * x * y + m22 * y * y;
  };
  auto clamp01 = [](double x) { return std::clamp(x, 0.0, 1.0); };
  std::vector<std::array<double, 2>> candidates;
  const double det = m11 * m22 - m12 * m12;
  if (det > 1e-300) {
    candidates.push_back({(v1 * m22 - v2 * m12) / det, (v2 * m11 - v1 * m12) / det});
  }
  for (double fixed : {0.0, 1.0}) {
    if (m22 > 0.0) candidates.push_back({fixed, clamp01((v2 - m12 * fixed) / m22)});
    if (m11 > 0.0) candidates.push_back({clamp01((v1 - m12 * fixed) / m11), fixed});
    candidates.push_back({fixed, 0.0});
    candidates.push_back({fixed, 1.0});
  }
  double best = std::numeric_limits<double>::infinity();
  for (const auto& c : candidates) {
    if (c[0] < 0.0 || c[0] > 1.0 || c[1] < 0.0 || c[1] > 1.0) continue;
    const double e = energy(c[0], c[1]);
    if (e < best) {
      best = e;
      a = c[0];
      b = c[1];
    }
  }
  return best;
}

class ApproximationObjective {
 public:
  explicit ApproximationObjective(std::vector<WeightedPair> pairs) : pairs_(std::move(pairs)) {
    for (const WeightedPair& p : pairs_) {
      for (int c = 0; c < 3; ++c) norm_ += p.weight * p.reference[c] * p.reference[c];
    }
    if (!(norm_ > 0.0)) throw InvalidArgument("the fitted BRDF is zero everywhere: nothing to approximate");
  }

  /// Relative squared error of the best colours for these roughnesses; fills `out`.
  double operator()(double alpha_x, double alpha_y, double tangent_angle, GgxParameters& out) {
    ++evaluations_;
    GgxParameters shape;
    shape.alpha_x = alpha_x;
    shape.alpha_y = alpha_y;
    shape.tangent_angle = tangent_angle;
    const AnisotropicGgx ggx(shape);
    double m11 = 0, m12 = 0, m22 = 0;
    std::array<double, 3> v1{}, v2{}, c0{};
    for (const WeightedPair& p : pairs_) {
      const Vec3 h = half_vector(p.k1, p.k2);
      const double lobe = ggx.distribution(h) * ggx.masking(p.k1) * ggx.masking(p.k2) /
                          (4.0 * p.k1.z * p.k2.z);
      const double rise = std::pow(1.0 - std::clamp(p.k1.dot(h), 0.0, 1.0), 5.0);
      const double basis1 = 1.0 / kPi;
      const double basis2 = lobe * (1.0 - rise);
      m11 += p.weight * basis1 * basis1;
      m12 += p.weight * basis1 * basis2;
      m22 += p.weight * basis2 * basis2;
      for (int c = 0; c < 3; ++c) {
        // The Schlick rise towards grazing has coefficient 1 whatever r0 is.
        const double residual = p.reference[c] - lobe * rise;
        v1[c] += p.weight * basis1 * residual;
        v2[c] += p.weight * basis2 * residual;
        c0[c] += p.weight * residual * residual;
      }
    }
    double total = 0.0;
    out = shape;
    for (int c = 0; c < 3; ++c) {
      total += std::max(0.0, box_least_squares(m11, m12, m22, v1[c], v2[c], c0[c], out.rho_d[c],
                                               out.r0[c]));
    }
    return total / norm_;
  }

  int evaluations() const { return evaluations_; }

 private:
  std::vector<WeightedPair> pairs_;
  double norm_ = 0.0;
  int evaluations_ = 0;
};

/// Nelder-Mead on f over R^n from `start` with initial steps `step`.
std::vector<double> nelder_mead(const std::function<double(const std::vector<double>&)>& f,
                                std::vector<double> start, const std::vector<double>& step,
                                int max_evaluations) {
  const std::size_t n = start.size();
  std::vector<std::vector<double>> simplex(n + 1, start);
  std::vector<double> values(n + 1);
  for (std::size_t i = 0; i < n; ++i) simplex[i + 1][i] += step[i];
  int used = 0;
  for (std::size_t i = 0; i <= n; ++i) values[i] = f(simplex[i]), ++used;
  while (used < max_evaluations) {
    std::vector<std::size_t> order(n + 1);
    for (std::size_t i = 0; i <= n; ++i) order[i] = i;
    std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return values[a] < values[b]; });
    const std::size_t best = order.front(), worst = order.back(), second = order[n - 1];
    if (values[worst] - values[best] < 1e-7 * (std::abs(values[best]) + 1e-12)) break;
    std::vector<double> centroid(n, 0.0);
    for (std::size_t i = 0; i <= n; ++i) {
      if (i == worst) continue;
      for (std::size_t d = 0; d < n; ++d) centroid[d] += simplex[i][d] / n;
    }
    auto along = [&](double t) {
      std::vector<double> x(n);
      for (std::size_t d = 0; d < n; ++d) x[d] = centroid[d] + t * (simplex[worst][d] - centroid[d]);
      return x;
    };
    const std::vector<double> reflected = along(-1.0);
    const double f_reflected = f(reflected);
    ++used;
    if (f_reflected < values[best]) {
      const std::vector<double> expanded = along(-2.0);
      const double f_expanded = f(expanded);
      ++used;
      if (f_expanded < f_reflected) {
        simplex[worst] = expanded, values[worst] = f_expanded;
      } else {
        simplex[worst] = reflected, values[worst] = f_reflected;
      }
    } else if (f_reflected < values[second]) {
      simplex[worst] = reflected, values[worst] = f_reflected;
    } else {
      const std::vector<double> contracted = along(0.5);
      const double f_contracted = f(contracted);
      ++used;
      if (f_contracted < values[worst]) {
        simplex[worst] = contracted, values[worst] = f_contracted;
      } else {
        for (std::size_t i = 0; i <= n; ++i) {
          if (i == best) continue;
          for (std::size_t d = 0; d < n; ++d) simplex[i][d] = 0.5 * (simplex[i][d] + simplex[best][d]);
          values[i] = f(simplex[i]);
          ++used;
        }
      }
    }
  }
  std::size_t best = 0;
  for (std::size_t i = 1; i <= n; ++i) {
    if (values[i] < values[best]) best = i;
  }
  return simplex[best];
}

// Why the bounds: below 1e-3 GGX is a mirror no grid resolves; above 2 it is flatter than
// Lambert and renderers clamp it anyway.
constexpr double kMinAlpha = 1e-3;
constexpr double kMaxAlpha = 2.0;
double alpha_from_log(double log_alpha) {
  return std::clamp(std::exp(log_alpha), kMinAlpha, kMaxAlpha);
}

/// Renderers take the larger roughness along the tangent: swaps the axes by turning 90 deg, and
/// folds the angle into (-pi/2, pi/2] (an axis and its opposite are the same axis).
void to_renderer_axes(double& alpha_x, double& alpha_y, double& angle) {
  if (alpha_y > alpha_x) std::swap(alpha_x, alpha_y), angle += kHalfPi;
  angle = wrap_angle(angle, kPi);
  if (angle > kHalfPi) angle -= kPi;
}

}  // namespace

GgxApproximation fit_ggx_approximation(const FittedBrdf& brdf, const ApproximationGrid& grid) {
  ApproximationObjective objective(pair_grid(brdf, grid));
  GgxApproximation result;
  result.isotropic = true;
  for (int lobe = 0; lobe < brdf.lobe_count(); ++lobe) {
    result.isotropic = result.isotropic && brdf.density(lobe).isotropic();
  }
  GgxParameters scratch;
  // Start: the first lobe's axes when the density is elliptical (GGX is its u = 1 - zeta^2),
  // else the best of a few isotropic roughnesses.
  const DensityParameters& lobe = brdf.parameters().lobes.front();
  double start_x = 0.2, start_y = 0.2, start_angle = 0.0;
  if (lobe.form == DensityForm::elliptical) {
    // The closed-form profile is GGX of roughness alpha / sqrt(beta) when nu = 1.
    const double shrink = lobe.profile == ProfileShape::student_t ? 1.0 / std::sqrt(lobe.profile_beta) : 1.0;
    start_x = lobe.alpha_x * shrink;
    start_y = lobe.alpha_y * shrink;
    start_angle = lobe.phi0;
  }
  // A fit refined as GGX with Schlick's amplitude (fit/ggx_refinement.h) is its own stand-in:
  // no search, the colours solved as for every trial.
  const FitParameters& fitted = brdf.parameters();
  bool exact = fitted.lobes.size() == 1 && is_ggx_profile(lobe) && fitted.fresnel_exponent == kSchlickRiseExponent;
  for (int c = 0; c < 3 && exact; ++c) {
    exact = std::abs(fitted.fresnel_rise[c] - (1.0 - fitted.fresnel_r0[c])) <= 1e-12 && fitted.fresnel_r0[c] >= 0.0 &&
            fitted.fresnel_r0[c] <= 1.0 && fitted.rho_d[c] >= 0.0 && fitted.rho_d[c] <= 1.0;
  }
  if (exact) {
    double alpha_x = start_x, alpha_y = start_y, angle = result.isotropic ? 0.0 : start_angle;
    to_renderer_axes(alpha_x, alpha_y, angle);
    const double relative = objective(alpha_x, alpha_y, angle, scratch);
    result.ggx = scratch;
    result.rel_rms_cos = std::sqrt(std::max(0.0, relative));
    result.objective_evaluations = objective.evaluations();
    return result;
  }
  double best_start = objective(start_x, start_y, start_angle, scratch);
  for (double alpha : {0.01, 0.03, 0.1, 0.3, 0.6}) {
    const double value = objective(alpha, alpha, start_angle, scratch);
    if (value < best_start) best_start = value, start_x = start_y = alpha;
  }
  if (result.isotropic) {
    const double start = std::log(std::sqrt(start_x * start_y));
    const auto best = nelder_mead(
        [&](const std::vector<double>& x) { return objective(alpha_from_log(x[0]), alpha_from_log(x[0]), 0.0, scratch); },
        {start}, {0.3}, 120);
    result.ggx.alpha_x = result.ggx.alpha_y = alpha_from_log(best[0]);
    result.ggx.tangent_angle = 0.0;
  } else {
    const auto best = nelder_mead(
        [&](const std::vector<double>& x) {
          return objective(alpha_from_log(x[0]), alpha_from_log(x[1]), x[2], scratch);
        },
        {std::log(start_x), std::log(start_y), start_angle}, {0.3, 0.3, 0.2}, 400);
    double alpha_x = alpha_from_log(best[0]), alpha_y = alpha_from_log(best[1]);
    double angle = best[2];
    to_renderer_axes(alpha_x, alpha_y, angle);
    result.ggx.alpha_x = alpha_x;
    result.ggx.alpha_y = alpha_y;
    result.ggx.tangent_angle = angle;
  }
  const double relative = objective(result.ggx.alpha_x, result.ggx.alpha_y, result.ggx.tangent_angle, scratch);
  result.ggx = scratch;
  result.rel_rms_cos = std::sqrt(std::max(0.0, relative));
  result.objective_evaluations = objective.evaluations();
  return result;
}

double approximation_error(const FittedBrdf& brdf, const BrdfFunction& stand_in,
                           const ApproximationGrid& grid) {
  double error = 0.0, norm = 0.0;
  for (const WeightedPair& p : pair_grid(brdf, grid)) {
    const Rgb value = stand_in.evaluate(p.k1, p.k2).value_or(Rgb{0.0, 0.0, 0.0});
    for (int c = 0; c < 3; ++c) {
      error += p.weight * (value[c] - p.reference[c]) * (value[c] - p.reference[c]);
      norm += p.weight * p.reference[c] * p.reference[c];
    }
  }
  if (!(norm > 0.0)) throw InvalidArgument("the fitted BRDF is zero everywhere");
  return std::sqrt(error / norm);
}

Rgb fit_diffuse_weights(const FittedBrdf& brdf, const std::function<Rgb(const Vec3&, const Vec3&)>& specular,
                        const std::function<double(const Vec3&, const Vec3&)>& shape, const Rgb& upper,
                        const ApproximationGrid& grid) {
  double shape_norm = 0.0;
  Rgb projection{0.0, 0.0, 0.0};
  for (const WeightedPair& p : pair_grid(brdf, grid)) {
    const double s = shape(p.k1, p.k2);
    const Rgb value = specular(p.k1, p.k2);
    shape_norm += p.weight * s * s;
    for (int c = 0; c < 3; ++c) projection[c] += p.weight * s * (p.reference[c] - value[c]);
  }
  Rgb weights{0.0, 0.0, 0.0};
  if (!(shape_norm > 0.0)) return weights;
  for (int c = 0; c < 3; ++c) weights[c] = std::clamp(projection[c] / shape_norm, 0.0, upper[c]);
  return weights;
}

FitParameters model_of_ggx(const GgxParameters& ggx) {
  FitParameters p;
  p.rho_d = ggx.rho_d;
  p.fresnel_r0 = ggx.r0;
  for (int c = 0; c < 3; ++c) p.fresnel_rise[c] = 1.0 - ggx.r0[c];
  p.fresnel_exponent = kSchlickRiseExponent;
  p.lobes = {ggx_lobe(ggx.alpha_x, ggx.alpha_y, ggx.tangent_angle)};
  return p;
}

}  // namespace brdfmap
