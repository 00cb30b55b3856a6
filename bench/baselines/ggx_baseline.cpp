#include "baselines/ggx_baseline.h"

#include <Eigen/Dense>
#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

#include "baselines/baseline_geometry.h"

namespace brdfmap::bench {
namespace {

using Vector = Eigen::Matrix<double, kGgxBaselineParameterCount, 1>;
using Matrix = Eigen::Matrix<double, kGgxBaselineParameterCount, kGgxBaselineParameterCount>;

// Why: bounds keep exp() of the log-coordinates inside a range where D and G stay finite.
constexpr double kMinAlpha = 1e-3;
constexpr double kMaxAlpha = 4.0;

double clamp(double v, double lo, double hi) { return v < lo ? lo : (v > hi ? hi : v); }

GgxBaselineParameters decode(const Vector& x) {
  GgxBaselineParameters p;
  for (int c = 0; c < 3; ++c) {
    p.rho_d[c] = std::exp(clamp(x[c], -30.0, 3.0));
    p.k_s[c] = std::exp(clamp(x[3 + c], -30.0, 10.0));
  }
  p.alpha_x = std::exp(clamp(x[6], std::log(kMinAlpha), std::log(kMaxAlpha)));
  p.alpha_y = std::exp(clamp(x[7], std::log(kMinAlpha), std::log(kMaxAlpha)));
  p.tangent_angle = x[8];
  p.r0 = 1.0 / (1.0 + std::exp(-clamp(x[9], -12.0, 12.0)));
  return p;
}

Vector encode(const GgxBaselineParameters& p) {
  Vector x;
  for (int c = 0; c < 3; ++c) {
    // Why: log(0) is -inf; a parameter at zero starts from a negligible positive value.
    x[c] = std::log(std::max(p.rho_d[c], 1e-6));
    x[3 + c] = std::log(std::max(p.k_s[c], 1e-8));
  }
  x[6] = std::log(p.alpha_x);
  x[7] = std::log(p.alpha_y);
  x[8] = p.tangent_angle;
  const double r0 = clamp(p.r0, 1e-5, 1.0 - 1e-5);
  x[9] = std::log(r0 / (1.0 - r0));
  return x;
}

double log_argument(double value_times_cos) {
  // Why: noisy measurements can be slightly negative; keep log's argument positive.
  return std::max(1.0 + value_times_cos, 1e-6);
}

struct Problem {
  const std::vector<PreparedSample>& samples;
  GgxResidual residual;

  double residual_of(const PreparedSample& s, int c, double model) const {
    if (residual == GgxResidual::log_cosine) {
      return std::log(log_argument(model * s.cos_theta_i)) -
             std::log(log_argument(s.value[c] * s.cos_theta_i));
    }
    return (model - s.value[c]) * s.cos_theta_i;
  }
  double derivative_of(const PreparedSample& s, double model) const {
    if (residual == GgxResidual::log_cosine) {
      return s.cos_theta_i / log_argument(model * s.cos_theta_i);
    }
    return s.cos_theta_i;
  }

  double cost(const Vector& x) const {
    const GgxBaselineParameters p = decode(x);
    double total = 0.0;
    for (const PreparedSample& s : samples) {
      const double shape = ggx_specular_shape(p, s.k1, s.k2);
      for (int c = 0; c < 3; ++c) {
        const double r = residual_of(s, c, p.rho_d[c] / kPi + p.k_s[c] * shape);
        total += r * r;
      }
    }
    return 0.5 * total;
  }

  /// Gauss-Newton normal equations J^T J and J^T r at x; returns the cost.
  double normal_equations(const Vector& x, Matrix& jtj, Vector& jtr) const {
    const GgxBaselineParameters p = decode(x);
    constexpr double kStep = 1e-6;
    std::array<GgxBaselineParameters, 4> shifted;
    for (int j = 0; j < 4; ++j) {
      Vector xs = x;
      xs[6 + j] += kStep;
      shifted[j] = decode(xs);
    }
    jtj.setZero();
    jtr.setZero();
    double total = 0.0;
    Vector row;
    for (const PreparedSample& s : samples) {
      const double shape = ggx_specular_shape(p, s.k1, s.k2);
      std::array<double, 4> d_shape;
      for (int j = 0; j < 4; ++j) {
        d_shape[j] = (ggx_specular_shape(shifted[j], s.k1, s.k2) - shape) / kStep;
      }
      for (int c = 0; c < 3; ++c) {
        const double model = p.rho_d[c] / kPi + p.k_s[c] * shape;
        const double r = residual_of(s, c, model);
        const double dr = derivative_of(s, model);
        row.setZero();
        row[c] = dr * p.rho_d[c] / kPi;
        row[3 + c] = dr * p.k_s[c] * shape;
        for (int j = 0; j < 4; ++j) row[6 + j] = dr * p.k_s[c] * d_shape[j];
        jtj.selfadjointView<Eigen::Upper>().rankUpdate(row);
        jtr += row * r;
        total += r * r;
      }
    }
    jtj = jtj.selfadjointView<Eigen::Upper>();
    return 0.5 * total;
  }
};

/// Runs LM from x for at most `iterations`; returns the final cost, updates x and counters.
double levenberg_marquardt(const Problem& problem, Vector& x, int iterations, double tolerance,
                           int& used) {
  Matrix jtj;
  Vector jtr;
  double lambda = 1e-3;
  double cost = problem.normal_equations(x, jtj, jtr);
  for (int it = 0; it < iterations; ++it) {
    ++used;
    bool accepted = false;
    double new_cost = cost;
    Vector candidate;
    for (int attempt = 0; attempt < 12 && !accepted; ++attempt) {
      Matrix damped = jtj;
      // Why: Marquardt's scaling by diag(J^T J), floored so a parameter with no influence
      // (e.g. the tangent angle of an isotropic start) still gets a well-posed step.
      for (int j = 0; j < kGgxBaselineParameterCount; ++j) {
        damped(j, j) += lambda * std::max(jtj(j, j), 1e-12);
      }
      const Vector step = damped.ldlt().solve(-jtr);
      candidate = x + step;
      new_cost = problem.cost(candidate);
      if (std::isfinite(new_cost) && new_cost < cost) {
        accepted = true;
      } else {
        lambda *= 6.0;
      }
    }
    if (!accepted) break;
    x = candidate;
    const double decrease = (cost - new_cost) / std::max(cost, 1e-300);
    lambda = std::max(lambda * 0.3, 1e-9);
    cost = problem.normal_equations(x, jtj, jtr);
    if (decrease < tolerance) break;
  }
  return cost;
}

}  // namespace

double ggx_specular_shape(const GgxBaselineParameters& p, const Vec3& k1, const Vec3& k2) {
  if (k1.z <= 0.0 || k2.z <= 0.0) return 0.0;
  const Vec3 h = half_vector(k1, k2);
  const double cos_a = std::cos(p.tangent_angle), sin_a = std::sin(p.tangent_angle);
  auto rotate = [&](const Vec3& v) {
    return Vec3{v.x * cos_a + v.y * sin_a, -v.x * sin_a + v.y * cos_a, v.z};
  };
  const Vec3 hr = rotate(h), k1r = rotate(k1), k2r = rotate(k2);
  const double ax2 = p.alpha_x * p.alpha_x, ay2 = p.alpha_y * p.alpha_y;
  const double q = hr.x * hr.x / ax2 + hr.y * hr.y / ay2 + hr.z * hr.z;
  const double distribution = 1.0 / (kPi * p.alpha_x * p.alpha_y * q * q);
  auto masking = [&](const Vec3& k) {
    const double t2 = (ax2 * k.x * k.x + ay2 * k.y * k.y) / (k.z * k.z);
    return 2.0 / (1.0 + std::sqrt(1.0 + t2));
  };
  const double fresnel = schlick_fresnel(p.r0, k1.dot(h));
  return distribution * masking(k1r) * masking(k2r) * fresnel / (4.0 * k1.z * k2.z);
}

std::optional<Rgb> GgxBaselineBrdf::evaluate(const Vec3& k1, const Vec3& k2) const {
  if (k1.z <= 0.0 || k2.z <= 0.0) return Rgb{0.0, 0.0, 0.0};
  const double shape = ggx_specular_shape(parameters_, k1, k2);
  Rgb out;
  for (int c = 0; c < 3; ++c) out[c] = parameters_.rho_d[c] / kPi + parameters_.k_s[c] * shape;
  return out;
}

GgxFitResult fit_ggx_baseline(const BrdfTable& table, const GgxFitOptions& options) {
  const std::vector<PreparedSample> samples = prepare_samples(table);
  const Problem problem{samples, options.residual};

  struct Start {
    double alpha_x, alpha_y, tangent_angle;
  };
  const std::array<Start, 7> starts{{{0.05, 0.05, 0.0},
                                      {0.15, 0.15, 0.0},
                                      {0.4, 0.4, 0.0},
                                      {0.05, 0.3, 0.0},
                                      {0.05, 0.3, 0.25 * kPi},
                                      {0.05, 0.3, 0.5 * kPi},
                                      {0.05, 0.3, 0.75 * kPi}}};
  GgxFitResult result;
  Vector best_x;
  double best_cost = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < starts.size(); ++i) {
    GgxBaselineParameters p;
    p.alpha_x = starts[i].alpha_x;
    p.alpha_y = starts[i].alpha_y;
    p.tangent_angle = starts[i].tangent_angle;
    p.r0 = 0.5;
    // Linear parameters of the start: non-negative LS of f ~ rho_d/pi + k_s S, cos^2-weighted.
    std::vector<double> shape(samples.size()), weight(samples.size()), value(samples.size());
    for (std::size_t s = 0; s < samples.size(); ++s) {
      shape[s] = ggx_specular_shape(p, samples[s].k1, samples[s].k2);
      weight[s] = samples[s].cos_theta_i * samples[s].cos_theta_i;
    }
    for (int c = 0; c < 3; ++c) {
      for (std::size_t s = 0; s < samples.size(); ++s) value[s] = samples[s].value[c];
      const NonNegativePair pair = fit_non_negative_pair(shape, value, weight);
      p.rho_d[c] = pair.a * kPi;
      p.k_s[c] = pair.b;
    }
    Vector x = encode(p);
    const double cost =
        levenberg_marquardt(problem, x, options.start_iterations, 0.0, result.iterations);
    if (cost < best_cost) {
      best_cost = cost;
      best_x = x;
      result.best_start = static_cast<int>(i);
    }
  }
  best_cost = levenberg_marquardt(problem, best_x, options.max_iterations, options.tolerance,
                                  result.iterations);
  result.parameters = decode(best_x);
  // The model is unchanged by turning the tangent through pi: report the angle in [0, pi).
  result.parameters.tangent_angle = wrap_angle(result.parameters.tangent_angle, kPi);
  result.cost = best_cost;
  return result;
}

const char* to_string(GgxResidual residual) {
  return residual == GgxResidual::log_cosine ? "log_cosine" : "cosine_weighted";
}

}  // namespace brdfmap::bench
