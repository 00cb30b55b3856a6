// Levenberg-Marquardt over the GGX roughness with the amplitude and rho_d solved inside.
#include "fit/ggx_refinement.h"

#include <Eigen/Dense>

#include <algorithm>
#include <cmath>
#include <limits>

#include "fit/sample_directions.h"
#include "math/double_pair.h"
#include "model/lobe.h"
#include "model/microfacet_density.h"
#include "model/model_parameters.h"
#include "model/shadowing_table.h"

namespace brdfmap {

namespace {

// Roughness searched within [kMinAlpha, kMaxAlpha] (log space): beyond it the lobe is a mirror
// or flat, which no refinement of a fitted lobe should reach.
constexpr double kMinAlpha = 1e-4;
constexpr double kMaxAlpha = 10.0;
// Forward-difference step of the Jacobian, relative to max(1, |theta|): the Jacobian is then
// good to ~1e-7, and Gauss-Newton on a zero-residual problem contracts by about that factor per
// iteration.
constexpr double kDifferenceStep = 1e-7;
// Converged when an accepted step lowers the squared residual by less than this fraction.
constexpr double kRelativeDecrease = 1e-12;
// Samples of the subset the first iterations run on, and the iterations on all samples after
// it (refine_ggx).
constexpr std::size_t kSubsetSamples = 8192;
constexpr int kFullIterations = 1;
constexpr int kSubsetIterations = 8;
// Damping increases (x8 each) tried in one iteration before the refinement stops.
constexpr int kMaxRejections = 1;
// A squared residual below this fraction of the values' is rounding (a relative RMS of two
// machine epsilons): no step is tried from there.
constexpr double kRoundingFloor = 4.0 * 4.93e-32;

/// The refined numbers: log alpha (isotropic) or log alpha_x, log alpha_y, phi0; then r.
int parameters_of(const GgxRefinementSettings& settings) {
  return (settings.isotropic ? 1 : 3) + (settings.tie == RiseTie::ratio && settings.refine_ratio ? 1 : 0);
}

struct Trial {
  Eigen::VectorXd residual;
  double squared = std::numeric_limits<double>::infinity();
  Rgb rho_d{}, normal{}, rise{};
  double ratio = 1.0;
};

class Problem {
 public:
  /// `weights`: one per sample in place of PreparedSample::weight, or null; `directions`: the
  /// samples' grouped directions, or null to group them here.
  Problem(const std::vector<PreparedSample>& samples, const GgxRefinementSettings& settings,
          const std::vector<double>* weights = nullptr, const SampleDirections* directions = nullptr)
      : samples_(samples),
        settings_(settings),
        half_vectors_(directions ? directions->h : distinct_directions(samples, &PreparedSample::h)),
        viewers_(directions ? directions->k2 : distinct_directions(samples, &PreparedSample::k2)),
        lobe_(samples.size()),
        rise_(samples.size()),
        root_w_(samples.size()) {
    for (std::size_t i = 0; i < samples.size(); ++i) {
      rise_[i] = rise_term(samples[i].cos_d, settings.rise_exponent);
      root_w_[i] = std::sqrt(weights ? (*weights)[i] : samples[i].weight);
    }
  }

  int parameter_count() const { return parameters_of(settings_); }

  /// theta = (log alpha_x[, log alpha_y, phi0][, r]).
  void unpack(const Eigen::VectorXd& theta, double ratio_fixed, double& ax, double& ay, double& phi0,
              double& ratio) const {
    ax = std::exp(theta[0]);
    ay = settings_.isotropic ? ax : std::exp(theta[1]);
    phi0 = settings_.isotropic ? 0.0 : theta[2];
    ratio = settings_.tie == RiseTie::ratio && settings_.refine_ratio ? theta[parameter_count() - 1] : ratio_fixed;
  }

  /// Fills `out` for the parameters theta; false when the trial is not finite or out of range.
  bool evaluate(const Eigen::VectorXd& theta, double ratio_fixed, Trial& out) {
    double ax, ay, phi0, ratio;
    unpack(theta, ratio_fixed, ax, ay, phi0, ratio);
    out.squared = std::numeric_limits<double>::infinity();
    if (!(ax >= kMinAlpha && ax <= kMaxAlpha && ay >= kMinAlpha && ay <= kMaxAlpha) || !std::isfinite(phi0) ||
        !std::isfinite(ratio)) {
      return false;
    }
    const DensityParameters dp = ggx_lobe(ax, ay, phi0);
    const Lobe lobe(dp);
    const MicrofacetDensity& density = lobe.density();
    const ShadowingTable& table = lobe.shadowing();
    const std::size_t n = samples_.size();
    // Tables list the outgoing directions of one incidence together: g(k1) is computed once
    // per run of equal k1; p(h) and g(k2) once per distinct direction (sample_directions.h).
    const std::vector<double> p = half_vectors_.evaluate([&](const Vec3& h) { return density.evaluate_fast(h); });
    const std::vector<double> g2 = viewers_.evaluate([&](const Vec3& k) { return table.g(k); });
    Vec3 last_k1{0.0, 0.0, -1.0};
    double quarter_over_g1 = 0.0;
    for (std::size_t i = 0; i < n; ++i) {
      const PreparedSample& s = samples_[i];
      if (s.k1.x != last_k1.x || s.k1.y != last_k1.y || s.k1.z != last_k1.z) {
        last_k1 = s.k1;
        quarter_over_g1 = lobe.direction_factor(table.g(s.k1));
      }
      const double k = Lobe::factor(p[static_cast<std::size_t>(half_vectors_.of_sample[i])], quarter_over_g1,
                                    g2[static_cast<std::size_t>(viewers_.of_sample[i])]);
      lobe_[i] = std::isfinite(k) ? k : 0.0;
    }
    if (settings_.tie == RiseTie::ratio) {
      solve_amplitude<2>(ratio, out);
    } else {
      solve_amplitude<3>(ratio, out);
    }
    return std::isfinite(out.squared);
  }

  // The columns are the same in every channel (only the values differ): one n x k matrix A
  // (row i: sqrt(w) (1/pi, K, K q), or (1/pi, K (1 - r q)) with the ratio tie: Columns 2) and
  // three right-hand sides. Normal equations on unit-scaled columns, then one step of iterative
  // refinement: the first solve leaves errors of the conditioning squared times the machine
  // epsilon (~1e-14 in a_c on a GGX plastic), the solve of the residual's projection removes
  // them, so on samples the model fits exactly the amplitude is exact to rounding too. Three
  // passes over the samples: the first makes A and the right-hand sides (kept for the other two:
  // a row costs more to make than to read) with the normal equations. Columns is a template
  // parameter so that the passes' loops over the columns unroll and their sums stay in registers.
  template <int Columns>
  void solve_amplitude(double ratio, Trial& out) const {
    const std::size_t n = samples_.size();
    auto row_of = [&](std::size_t i, double* row, double* rhs) {
      const double w = root_w_[i], k = lobe_[i], q = rise_[i];
      row[0] = w / kPi;
      if constexpr (Columns == 2) {
        row[1] = w * k * (1.0 - ratio * q);
        for (int c = 0; c < 3; ++c) rhs[c] = w * (samples_[i].value[c] - ratio * k * q);
      } else {
        row[1] = w * k;
        row[2] = w * k * q;
        for (int c = 0; c < 3; ++c) rhs[c] = w * samples_[i].value[c];
      }
    };
    double gram[Columns][Columns] = {};
    double projected[Columns][3] = {};  // A^T Y, one column per channel
    // The rows are made once, in the first pass, and read by the other two; channels 0 and 1 of
    // each sum are added as a pair (math/double_pair.h: each lane rounds as the scalar sum),
    // channel 2 alone.
    rows_.resize(n * Columns);
    rhs_.resize(n * 3);
    double* const rows = rows_.data();
    double* const rhss = rhs_.data();
    for (std::size_t i = 0; i < n; ++i) {
      double* row = rows + i * Columns;
      double* rhs = rhss + i * 3;
      row_of(i, row, rhs);
      const DoublePair rhs01 = load_pair(rhs);
      for (int j = 0; j < Columns; ++j) {
        for (int l = j; l < Columns; ++l) gram[j][l] += row[j] * row[l];
        const DoublePair rj{row[j], row[j]};
        store_pair(projected[j], load_pair(projected[j]) + rj * rhs01);
        projected[j][2] += row[j] * rhs[2];
      }
    }
    Eigen::MatrixXd g(Columns, Columns), right(Columns, 3);
    for (int j = 0; j < Columns; ++j) {
      for (int l = 0; l < Columns; ++l) g(j, l) = l >= j ? gram[j][l] : gram[l][j];
      for (int c = 0; c < 3; ++c) right(j, c) = projected[j][c];
    }
    Eigen::VectorXd scale(Columns);
    for (int j = 0; j < Columns; ++j) scale[j] = g(j, j) > 0.0 ? 1.0 / std::sqrt(g(j, j)) : 1.0;
    const Eigen::LDLT<Eigen::MatrixXd> solver(scale.asDiagonal() * g * scale.asDiagonal());
    auto solve = [&](const Eigen::MatrixXd& b) -> Eigen::MatrixXd {
      return scale.asDiagonal() * solver.solve(scale.asDiagonal() * b);
    };
    Eigen::MatrixXd x = solve(right);
    double xs[Columns][3];
    DoublePair x01[Columns];  // channels 0 and 1 of xs
    auto copy_x = [&] {
      for (int j = 0; j < Columns; ++j) {
        for (int c = 0; c < 3; ++c) xs[j][c] = x(j, c);
        x01[j] = load_pair(xs[j]);
      }
    };
    copy_x();
    double correction[Columns][3] = {};
    for (std::size_t i = 0; i < n; ++i) {
      const double* row = rows + i * Columns;
      const double* rhs = rhss + i * 3;
      DoublePair r01 = load_pair(rhs);
      double r2 = rhs[2];
      for (int j = 0; j < Columns; ++j) {
        const DoublePair rj{row[j], row[j]};
        r01 -= rj * x01[j];
        r2 -= row[j] * xs[j][2];
      }
      for (int j = 0; j < Columns; ++j) {
        const DoublePair rj{row[j], row[j]};
        store_pair(correction[j], load_pair(correction[j]) + rj * r01);
        correction[j][2] += row[j] * r2;
      }
    }
    for (int j = 0; j < Columns; ++j) {
      for (int c = 0; c < 3; ++c) right(j, c) = correction[j][c];
    }
    x += solve(right);
    copy_x();
    out.residual.resize(static_cast<Eigen::Index>(3 * n));
    double* const residual = out.residual.data();
    double squared = 0.0;
    for (std::size_t i = 0; i < n; ++i) {
      const double* row = rows + i * Columns;
      const double* rhs = rhss + i * 3;
      DoublePair r01 = -load_pair(rhs);
      double r2 = -rhs[2];
      for (int j = 0; j < Columns; ++j) {
        const DoublePair rj{row[j], row[j]};
        r01 += rj * x01[j];
        r2 += row[j] * xs[j][2];
      }
      residual[i] = r01[0];
      residual[n + i] = r01[1];
      residual[2 * n + i] = r2;
      squared += r01[0] * r01[0];
      squared += r01[1] * r01[1];
      squared += r2 * r2;
    }
    out.squared = squared;
    out.ratio = ratio;
    for (int c = 0; c < 3; ++c) {
      out.rho_d[c] = xs[0][c];
      out.normal[c] = xs[1][c];
      out.rise[c] = Columns == 2 ? ratio * (1.0 - xs[1][c]) : xs[2][c];
    }
  }

  /// The physical constraints of the amplitude (fresnel_fit.h): rho_d in [0, rho_d_max],
  /// F = a + b q >= 0 over q in [0, 1], and F <= 1 when bounded.
  bool admissible(const Trial& t) const {
    for (int c = 0; c < 3; ++c) {
      if (!(t.rho_d[c] >= 0.0 && t.rho_d[c] <= settings_.rho_d_max[c])) return false;
      const double normal = t.normal[c], grazing = t.normal[c] + t.rise[c];
      if (!(normal >= 0.0 && grazing >= 0.0)) return false;
      // Schlick's tie puts F(grazing) at 1 exactly, up to rounding.
      if (settings_.bounded && !(normal <= 1.0 + 1e-12 && grazing <= 1.0 + 1e-12)) return false;
    }
    return true;
  }

 private:
  const std::vector<PreparedSample>& samples_;
  GgxRefinementSettings settings_;
  DistinctDirections half_vectors_, viewers_;  ///< the samples' h and k2, grouped
  std::vector<double> lobe_, rise_, root_w_;
  // Scratch of solve_amplitude, kept between the trials (not state: each overwrites it): the
  // rows of A and the right-hand sides.
  mutable std::vector<double> rows_, rhs_;
};

}  // namespace

double ggx_alpha_from_student_t(double alpha, double beta, double nu) {
  return alpha * std::sqrt(2.0 * nu / (beta * (nu + 1.0)));
}

namespace {

/// Levenberg-Marquardt from theta (updated in place) with `current` its evaluated trial;
/// returns the iterations taken, or -1 when a trial could not be evaluated at all.
/// `last_change` is the norm of the residuals' change in the last iteration: 0 when that
/// iteration took no step (converged: no decrease predicted or found, or at rounding), the
/// accepted step's change when the iteration limit ended the loop after a step.
int levenberg_marquardt(Problem& problem, Eigen::VectorXd& theta, double ratio, int max_iterations,
                        double norm, Trial& current, double& last_change) {
  const int p = problem.parameter_count();
  double lambda = 1e-3;
  Trial shifted, trial;
  Eigen::MatrixXd jacobian(current.residual.size(), p);
  int iteration = 0;
  last_change = 0.0;
  while (iteration < max_iterations && current.squared > kRoundingFloor * norm) {
    ++iteration;
    last_change = 0.0;
    for (int j = 0; j < p; ++j) {
      Eigen::VectorXd moved = theta;
      const double step = kDifferenceStep * std::max(1.0, std::fabs(theta[j]));
      moved[j] += step;
      if (!problem.evaluate(moved, ratio, shifted)) {
        moved[j] = theta[j] - step;
        if (!problem.evaluate(moved, ratio, shifted)) return -1;
        jacobian.col(j) = (current.residual - shifted.residual) / step;
      } else {
        jacobian.col(j) = (shifted.residual - current.residual) / step;
      }
    }
    const Eigen::MatrixXd normal = jacobian.transpose() * jacobian;
    const Eigen::VectorXd gradient = jacobian.transpose() * current.residual;
    bool accepted = false;
    double decrease = 0.0;
    for (int rejected = 0; rejected <= kMaxRejections; ++rejected) {
      Eigen::MatrixXd damped = normal;
      for (int j = 0; j < p; ++j) damped(j, j) += lambda * std::max(normal(j, j), 1e-300);
      const Eigen::VectorXd delta = damped.ldlt().solve(-gradient);
      if (!delta.allFinite()) break;
      // The decrease the linearised model predicts; below the tolerance the step is not even
      // tried (the last iteration of a converged refinement costs the Jacobian only).
      const double predicted = -(2.0 * gradient.dot(delta) + delta.dot(normal * delta));
      if (!(predicted > kRelativeDecrease * current.squared)) break;
      const Eigen::VectorXd candidate = theta + delta;
      if (problem.evaluate(candidate, ratio, trial) && trial.squared < current.squared) {
        decrease = current.squared - trial.squared;
        last_change = (trial.residual - current.residual).norm();
        theta = candidate;
        std::swap(current, trial);
        lambda = std::max(lambda / 4.0, 1e-12);
        accepted = true;
        break;
      }
      lambda *= 8.0;
    }
    if (!accepted || decrease <= kRelativeDecrease * (current.squared + decrease)) break;
  }
  return iteration;
}

}  // namespace

GgxRefinement refine_ggx(const std::vector<PreparedSample>& samples, const GgxRefinementStart& start,
                         const GgxRefinementSettings& settings, const std::vector<double>& weights,
                         const SampleDirections* directions) {
  // Directions of other samples are not these samples' groups.
  if (directions && directions->h.of_sample.size() != samples.size()) directions = nullptr;
  GgxRefinement out;
  if (samples.empty()) return out;
  if (!weights.empty() && weights.size() != samples.size()) return out;
  const std::vector<double>* weight_of = weights.empty() ? nullptr : &weights;
  auto weight = [&](std::size_t i) { return weight_of ? weights[i] : samples[i].weight; };
  double norm = 0.0;
  for (std::size_t i = 0; i < samples.size(); ++i) {
    for (int c = 0; c < 3; ++c) norm += weight(i) * samples[i].value[c] * samples[i].value[c];
  }
  if (!(norm > 0.0)) return out;
  const int p = parameters_of(settings);
  Eigen::VectorXd theta(p);
  theta[0] = std::log(start.alpha_x);
  if (!settings.isotropic) {
    theta[1] = std::log(start.alpha_y);
    theta[2] = start.phi0;
  }
  if (settings.tie == RiseTie::ratio && settings.refine_ratio) theta[p - 1] = start.ratio;
  int iterations = 0;
  int full_iterations = settings.max_iterations;
  // A large table: the iterations from the start run on every k-th sample (a regular subset
  // of about kSubsetSamples), and kFullIterations on all of them. On an exact GGX the subset's
  // optimum is already the truth's (the full stage then costs one evaluation and a Jacobian);
  // on noisy samples it is close, and one Gauss-Newton step from there is converged (a second
  // changed no figure of the benchmark's noisy cases).
  if (samples.size() > 2 * kSubsetSamples) {
    full_iterations = kFullIterations;
    const std::size_t stride = samples.size() / kSubsetSamples;
    std::vector<PreparedSample> subset;
    subset.reserve(samples.size() / stride + 1);
    double subset_norm = 0.0;
    for (std::size_t i = 0; i < samples.size(); i += stride) {
      subset.push_back(samples[i]);
      subset.back().weight = weight(i);
      for (int c = 0; c < 3; ++c) subset_norm += weight(i) * samples[i].value[c] * samples[i].value[c];
    }
    Problem coarse(subset, settings);
    Trial trial;
    if (coarse.evaluate(theta, start.ratio, trial)) {
      Eigen::VectorXd refined = theta;
      double subset_change = 0.0;
      const int taken = levenberg_marquardt(coarse, refined, start.ratio, std::min(settings.max_iterations, kSubsetIterations),
                                            subset_norm, trial, subset_change);
      if (taken > 0) {
        theta = refined;
        iterations += taken;
      }
      if (taken >= 0 && trial.squared > settings.screen_error * subset_norm) {
        out.screened_out = true;
        out.error = trial.squared / subset_norm;
        out.iterations = iterations;
        return out;
      }
    }
  }
  // All samples' per-sample terms, built only now: a lobe screened out above never needs them.
  Problem problem(samples, settings, weight_of, directions);
  Trial current;
  if (!problem.evaluate(theta, start.ratio, current)) return out;
  double change = 0.0;
  const int taken = levenberg_marquardt(problem, theta, start.ratio, full_iterations, norm, current, change);
  if (taken < 0) return out;
  out.last_change = change / std::sqrt(norm);
  iterations += taken;
  double ax, ay, phi0, ratio;
  problem.unpack(theta, start.ratio, ax, ay, phi0, ratio);
  out.alpha_x = ax;
  out.alpha_y = ay;
  out.phi0 = phi0;
  out.ratio = current.ratio;
  out.rho_d = current.rho_d;
  out.normal = current.normal;
  out.rise = current.rise;
  out.error = current.squared / norm;
  out.iterations = iterations;
  out.valid = problem.admissible(current);
  return out;
}

}  // namespace brdfmap
