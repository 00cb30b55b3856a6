// The robust log-ratio fit of the GGX-plus-body model (log_ratio_fit.h).
#include "fit/log_ratio_fit.h"

#include <array>
#include <limits>
#include <type_traits>

#include "fit/shared_rise.h"

namespace brdfmap {

namespace {

// Parameter vector: ln alpha, s, rho_d (3), a (3), g (3), the sample normal's x and y.
constexpr int kCount = 13;
using Vector = std::array<double, kCount>;
using Matrix = std::array<std::array<double, kCount>, kCount>;
constexpr int kAlpha = 0, kGrazing = 1, kRhoD = 2, kNormal = 5, kGrazingAmplitude = 8, kTiltX = 11, kTiltY = 12;
// Step of the tilt's finite-difference derivative (1e-6 of a radian).
constexpr double kTiltStep = 1e-6;
// Roughness range: below 1e-3 a lobe is narrower than any goniometer resolves; above 1.5 it is
// flatter than a Lambertian surface's facets.
constexpr double kMinAlpha = 1e-3, kMaxAlpha = 1.5;
// Relative step of ln alpha for the finite-difference derivative of the lobe.
constexpr double kAlphaStep = 1e-6;

/// GGX with Smith masking, D G1(k1) G1(k2) / (4 cos theta_i cos theta_o), from h.n, k1.n, k2.n.
double ggx_lobe(double h_n, double ci, double co, double alpha) {
  const double a2 = alpha * alpha;
  const double ch = std::clamp(h_n, 0.0, 1.0);
  const double d = ch * ch * (a2 - 1.0) + 1.0;
  const double density = a2 / (kPi * d * d);
  auto g1 = [a2](double c) { return 2.0 * c / (c + std::sqrt(a2 + (1.0 - a2) * c * c)); };
  return density * g1(ci) * g1(co) / (4.0 * ci * co);
}

double ggx_lobe_value(const PreparedSample& s, double alpha) { return ggx_lobe(s.h.z, s.k1.z, s.k2.z, alpha); }

/// The lobe at `s` for a sample whose normal is `n` (0 where a direction is at or below its
/// horizon).
double tilted_lobe(const PreparedSample& s, double alpha, const Vec3& n) {
  const double ci = s.k1.dot(n), co = s.k2.dot(n);
  if (ci <= 1e-9 || co <= 1e-9) return 0.0;
  return ggx_lobe(s.h.dot(n), ci, co, alpha);
}

/// The GGX lobe at sample j as `response` reads it (the nodes' weighted mean when the sample is
/// spread, the sample's own value otherwise).
double response_lobe(const std::vector<PreparedSample>& samples, std::size_t j, double alpha,
                     const ResponseSamples* response) {
  if (response == nullptr || !response->spread(j)) return ggx_lobe_value(samples[j], alpha);
  double sum = 0.0;
  for (std::size_t q = response->first[j]; q < response->first[j + 1]; ++q) {
    sum += response->weight[q] * ggx_lobe_value(response->nodes[q], alpha);
  }
  return sum;
}

/// The GGX lobe at sample j for the sample normal `n`, read through `response` like
/// response_lobe.
double tilted_response_lobe(const std::vector<PreparedSample>& samples, std::size_t j, double alpha, const Vec3& n,
                            const ResponseSamples* response) {
  if (response == nullptr || !response->spread(j)) return tilted_lobe(samples[j], alpha, n);
  double sum = 0.0;
  for (std::size_t q = response->first[j]; q < response->first[j + 1]; ++q) {
    sum += response->weight[q] * tilted_lobe(response->nodes[q], alpha, n);
  }
  return sum;
}

Vec3 normal_of(double tilt_x, double tilt_y) {
  return Vec3{tilt_x, tilt_y, std::sqrt(std::max(1.0 - tilt_x * tilt_x - tilt_y * tilt_y, 0.0))};
}

double fifth(double c) {
  const double m = 1.0 - std::clamp(c, 0.0, 1.0);
  const double m2 = m * m;
  return m2 * m2 * m;
}

struct Bounds {
  Vector lo{}, hi{};
  std::array<bool, kCount> fixed{};
};

Bounds make_bounds(const LogRatioSettings& settings) {
  Bounds b;
  b.lo[kAlpha] = std::log(kMinAlpha);
  b.hi[kAlpha] = std::log(kMaxAlpha);
  b.lo[kGrazing] = 0.0;
  const bool grazing_free = settings.body != BodyKind::lambert;
  b.hi[kGrazing] = grazing_free ? 1.0 : 0.0;
  b.fixed[kGrazing] = !grazing_free;
  b.fixed[kAlpha] = settings.fixed_lobe != nullptr;
  const bool tilt_free = settings.fit_tilt && settings.fixed_lobe == nullptr;
  for (int i : {kTiltX, kTiltY}) {
    b.lo[i] = tilt_free ? -kMaxTilt : 0.0;
    b.hi[i] = tilt_free ? kMaxTilt : 0.0;
    b.fixed[i] = !tilt_free;
  }
  // Unbounded amplitude: F may exceed 1 (asked for), but never go negative.
  const double amplitude_max = settings.bounded ? 1.0 : std::numeric_limits<double>::infinity();
  for (int c = 0; c < 3; ++c) {
    b.lo[kRhoD + c] = settings.rho_d_floor[c];
    b.hi[kRhoD + c] = std::max(settings.rho_d_ceiling, settings.rho_d_floor[c]);
    b.lo[kNormal + c] = 0.0;
    b.hi[kNormal + c] = amplitude_max;
    b.lo[kGrazingAmplitude + c] = 0.0;
    b.hi[kGrazingAmplitude + c] = amplitude_max;
  }
  return b;
}

Vector to_vector(const LogRatioModel& m) {
  Vector x{};
  x[kAlpha] = std::log(m.alpha);
  x[kGrazing] = m.grazing;
  x[kTiltX] = m.tilt_x;
  x[kTiltY] = m.tilt_y;
  for (int c = 0; c < 3; ++c) {
    x[kRhoD + c] = m.rho_d[c];
    x[kNormal + c] = m.normal[c];
    x[kGrazingAmplitude + c] = m.grazing_amplitude[c];
  }
  return x;
}

LogRatioModel to_model(const Vector& x, BodyKind body, const std::vector<DensityParameters>& lobes = {}) {
  LogRatioModel m;
  m.lobes = lobes;
  m.body = body;
  m.alpha = std::exp(x[kAlpha]);
  m.grazing = body != BodyKind::lambert ? x[kGrazing] : 0.0;
  m.tilt_x = x[kTiltX];
  m.tilt_y = x[kTiltY];
  for (int c = 0; c < 3; ++c) {
    m.rho_d[c] = x[kRhoD + c];
    m.normal[c] = x[kNormal + c];
    m.grazing_amplitude[c] = x[kGrazingAmplitude + c];
  }
  return m;
}

/// Solves A x = b (A symmetric positive definite after damping) by Gaussian elimination with
/// partial pivoting; false when a pivot vanishes.
bool solve(Matrix a, Vector b, Vector& x) {
  for (int col = 0; col < kCount; ++col) {
    int pivot = col;
    for (int r = col + 1; r < kCount; ++r) {
      if (std::abs(a[r][col]) > std::abs(a[pivot][col])) pivot = r;
    }
    if (!(std::abs(a[pivot][col]) > 1e-300)) return false;
    std::swap(a[pivot], a[col]);
    std::swap(b[pivot], b[col]);
    for (int r = col + 1; r < kCount; ++r) {
      const double f = a[r][col] / a[col][col];
      for (int k = col; k < kCount; ++k) a[r][k] -= f * a[col][k];
      b[r] -= f * b[col];
    }
  }
  for (int r = kCount - 1; r >= 0; --r) {
    double sum = b[r];
    for (int k = r + 1; k < kCount; ++k) sum -= a[r][k] * x[k];
    x[r] = sum / a[r][r];
  }
  return true;
}

/// f_c of sample j under `m` with the sample normal `n` (the tilt fit's values).
Rgb tilted_value(const std::vector<PreparedSample>& samples, std::size_t j, const LogRatioModel& m, double alpha,
                 const Vec3& n, const LogRatioSettings& settings) {
  const PreparedSample& s = samples[j];
  const double lobe = tilted_response_lobe(samples, j, alpha, n, settings.response);
  const double q = fifth(s.cos_d);
  const double ci = std::max(s.k1.dot(n), 0.0), co = std::max(s.k2.dot(n), 0.0);
  return m.channels(body_term(m.body, m.grazing, ci, co).factor, lobe, q);
}

/// The robust loss of the tilt fit.
double tilted_loss(const std::vector<PreparedSample>& samples, const std::vector<std::size_t>& use,
                   const LogRatioModel& m, const LogRatioSettings& settings) {
  const Vec3 n = normal_of(m.tilt_x, m.tilt_y);
  double sum = 0.0;
  for (std::size_t j : use) {
    const Rgb f = tilted_value(samples, j, m, m.alpha, n, settings);
    for (int c = 0; c < 3; ++c) {
      sum += robust_rho(settings.loss, log_ratio(f[c], samples[j].value[c], settings.epsilon), settings.delta);
    }
  }
  return std::isfinite(sum) ? sum : std::numeric_limits<double>::infinity();
}

/// The tilt fit's normal equations: every parameter's derivative by forward differences of the
/// lobe in ln alpha and in the tilt, the linear ones exactly.
void tilted_normal_equations(const std::vector<PreparedSample>& samples, const std::vector<std::size_t>& use,
                             const Vector& x, const LogRatioSettings& settings, Matrix& jtj, Vector& jtr) {
  for (auto& row : jtj) row.fill(0.0);
  jtr.fill(0.0);
  const LogRatioModel m = to_model(x, settings.body);
  const double alpha_up = m.alpha * std::exp(kAlphaStep);
  const Vec3 n = normal_of(m.tilt_x, m.tilt_y);
  const Vec3 nx = normal_of(m.tilt_x + kTiltStep, m.tilt_y), ny = normal_of(m.tilt_x, m.tilt_y + kTiltStep);
  const std::array<double, 3> diffuse = {m.rho_d[0] / kPi, m.rho_d[1] / kPi, m.rho_d[2] / kPi};
  for (std::size_t j : use) {
    const PreparedSample& s = samples[j];
    const Rgb f = tilted_value(samples, j, m, m.alpha, n, settings);
    const Rgb f_alpha = tilted_value(samples, j, m, alpha_up, n, settings);
    const Rgb f_x = tilted_value(samples, j, m, m.alpha, nx, settings);
    const Rgb f_y = tilted_value(samples, j, m, m.alpha, ny, settings);
    const double lobe = tilted_response_lobe(samples, j, m.alpha, n, settings.response);
    const double q = fifth(s.cos_d);
    const double ci = std::max(s.k1.dot(n), 0.0), co = std::max(s.k2.dot(n), 0.0);
    const BodyTerm term = body_term(m.body, m.grazing, ci, co);
    const double body_over_pi = term.factor / kPi;
    for (int c = 0; c < 3; ++c) {
      const double denominator = std::max(f[c], 0.0) + settings.epsilon;
      const double r = log_ratio(f[c], s.value[c], settings.epsilon);
      const double w = robust_weight(settings.loss, r, settings.delta);
      std::array<std::pair<int, double>, 7> d = {{
          {kAlpha, (f_alpha[c] - f[c]) / kAlphaStep / denominator},
          {kGrazing, diffuse[static_cast<std::size_t>(c)] * term.slope / denominator},
          {kRhoD + c, body_over_pi / denominator},
          {kNormal + c, lobe * (1.0 - q) / denominator},
          {kGrazingAmplitude + c, lobe * q / denominator},
          {kTiltX, (f_x[c] - f[c]) / kTiltStep / denominator},
          {kTiltY, (f_y[c] - f[c]) / kTiltStep / denominator},
      }};
      for (const auto& [a, da] : d) {
        jtr[a] += w * da * r;
        for (const auto& [b, db] : d) jtj[a][b] += w * da * db;
      }
    }
  }
}

/// The robust loss summed over the used samples and channels (infinite when not finite).
double total_loss(const std::vector<PreparedSample>& samples, const std::vector<std::size_t>& use,
                  const LogRatioModel& m, const LogRatioSettings& settings) {
  if (settings.fit_tilt && settings.fixed_lobe == nullptr) return tilted_loss(samples, use, m, settings);
  double sum = 0.0;
  for (std::size_t j : use) {
    const Rgb f = m.value(samples[j], settings.fixed_lobe ? (*settings.fixed_lobe)[j]
                                      : settings.response ? response_lobe(samples, j, m.alpha, settings.response)
                                                          : -1.0);
    for (int c = 0; c < 3; ++c) {
      sum += robust_rho(settings.loss, log_ratio(f[c], samples[j].value[c], settings.epsilon), settings.delta);
    }
  }
  return std::isfinite(sum) ? sum : std::numeric_limits<double>::infinity();
}

/// The IRLS normal equations J^T W J and J^T W r at x.
void normal_equations(const std::vector<PreparedSample>& samples, const std::vector<std::size_t>& use,
                      const Vector& x, const LogRatioSettings& settings, Matrix& jtj, Vector& jtr) {
  if (settings.fit_tilt && settings.fixed_lobe == nullptr) {
    tilted_normal_equations(samples, use, x, settings, jtj, jtr);
    return;
  }
  for (auto& row : jtj) row.fill(0.0);
  jtr.fill(0.0);
  const LogRatioModel m = to_model(x, settings.body);
  const double alpha_up = m.alpha * std::exp(kAlphaStep);
  // rho_d / pi per channel and body / pi per sample, once each (the same numbers as per value).
  const std::array<double, 3> diffuse = {m.rho_d[0] / kPi, m.rho_d[1] / kPi, m.rho_d[2] / kPi};
  // A value's gradient is nonzero at ln alpha, s and its channel's rho_d, a and g only (local
  // positions 0-4). The entries of ln alpha and s among themselves take every value's term, every
  // other nonzero entry one channel's: summed in these blocks (fixed offsets instead of the
  // positions' pairs), each entry gets the same terms in the same order, so the same numbers.
  double shared[2][2] = {{0.0, 0.0}, {0.0, 0.0}};
  double shared_r[2] = {0.0, 0.0};
  double block[3][5][5] = {};  // [c][p][q]; p, q both below 2 unused (`shared`)
  double block_r[3][5] = {};   // [c][p], p >= 2
  for (std::size_t j : use) {
    const PreparedSample& s = samples[j];
    const bool fixed = settings.fixed_lobe != nullptr;
    const double lobe = fixed ? (*settings.fixed_lobe)[j] : response_lobe(samples, j, m.alpha, settings.response);
    const double lobe_slope =
        fixed ? 0.0 : (response_lobe(samples, j, alpha_up, settings.response) - lobe) / kAlphaStep;
    const double q = fifth(s.cos_d);
    const BodyTerm term = body_term(m.body, m.grazing, s.k1.z, s.k2.z);
    const double body = term.factor;
    const double body_over_pi = body / kPi;
    for (int c = 0; c < 3; ++c) {
      const double amplitude = m.normal[c] + (m.grazing_amplitude[c] - m.normal[c]) * q;
      const double f = diffuse[static_cast<std::size_t>(c)] * body + lobe * amplitude;
      const double denominator = std::max(f, 0.0) + settings.epsilon;
      const double r = log_ratio(f, s.value[c], settings.epsilon);
      const double w = robust_weight(settings.loss, r, settings.delta);
      const double d[5] = {lobe_slope * amplitude / denominator,
                           diffuse[static_cast<std::size_t>(c)] * term.slope / denominator,
                           body_over_pi / denominator, lobe * (1.0 - q) / denominator, lobe * q / denominator};
      double wd[5];
      for (int p = 0; p < 5; ++p) wd[p] = w * d[p];
      double (&own)[5][5] = block[c];
      for (int p = 0; p < 2; ++p) {
        shared_r[p] += wd[p] * r;
        shared[p][0] += wd[p] * d[0];
        shared[p][1] += wd[p] * d[1];
        for (int k = 2; k < 5; ++k) own[p][k] += wd[p] * d[k];
      }
      for (int p = 2; p < 5; ++p) {
        block_r[c][p] += wd[p] * r;
        for (int k = 0; k < 5; ++k) own[p][k] += wd[p] * d[k];
      }
    }
  }
  for (int c = 0; c < 3; ++c) {
    const int at[5] = {kAlpha, kGrazing, kRhoD + c, kNormal + c, kGrazingAmplitude + c};
    for (int p = 0; p < 5; ++p) {
      if (p >= 2) jtr[at[p]] = block_r[c][p];
      for (int k = 0; k < 5; ++k) {
        if (p >= 2 || k >= 2) jtj[at[p]][at[k]] = block[c][p][k];
      }
    }
  }
  for (int p = 0; p < 2; ++p) {
    jtr[p == 0 ? kAlpha : kGrazing] = shared_r[p];
    for (int k = 0; k < 2; ++k) jtj[p == 0 ? kAlpha : kGrazing][k == 0 ? kAlpha : kGrazing] = shared[p][k];
  }
}

constexpr RiseSlots kRiseSlots{kNormal, kGrazingAmplitude};

Eigen::VectorXd to_eigen(const Vector& x) { return Eigen::Map<const Eigen::VectorXd>(x.data(), kCount); }

/// `reduce` (one of shared_rise.h's reductions, on Eigen's types) applied to jtj and jtr in
/// place; returns what it returns.
template <class Reduce>
auto reduce_in_place(Matrix& jtj, Vector& jtr, Reduce reduce) {
  Eigen::MatrixXd a(kCount, kCount);
  for (int i = 0; i < kCount; ++i) {
    for (int k = 0; k < kCount; ++k) a(i, k) = jtj[i][k];
  }
  Eigen::VectorXd b = to_eigen(jtr);
  const auto copy_back = [&] {
    for (int i = 0; i < kCount; ++i) {
      jtr[i] = b[i];
      for (int k = 0; k < kCount; ++k) jtj[i][k] = a(i, k);
    }
  };
  if constexpr (std::is_void_v<std::invoke_result_t<Reduce&, Eigen::MatrixXd&, Eigen::VectorXd&>>) {
    reduce(a, b);
    copy_back();
  } else {
    const auto out = reduce(a, b);
    copy_back();
    return out;
  }
}

/// The normal equations tied to the shared rise at x (shared_rise.h: tie_shared_rise), in place.
SharedRiseTie tie_shared_rise(Matrix& jtj, Vector& jtr, const Vector& x, bool bounded) {
  return reduce_in_place(jtj, jtr, [&](Eigen::MatrixXd& a, Eigen::VectorXd& b) {
    return tie_shared_rise(a, b, to_eigen(x), kRiseSlots, bounded);
  });
}

/// x with g_c = a_c + b (shared_rise.h).
void impose_shared_rise(Vector& x, double b, bool bounded) {
  Eigen::VectorXd e = to_eigen(x);
  impose_shared_rise(e, b, kRiseSlots, bounded);
  for (int c = 0; c < 3; ++c) x[kGrazingAmplitude + c] = e[kGrazingAmplitude + c];
}

/// The normal equations reduced to one amplitude for every channel (shared_rise.h), in place.
void reduce_to_neutral_amplitude(Matrix& jtj, Vector& jtr) {
  reduce_in_place(jtj, jtr,
                  [](Eigen::MatrixXd& a, Eigen::VectorXd& b) { reduce_to_neutral_amplitude(a, b, kRiseSlots); });
}

/// x with a_c = a_0 and g_c = g_0 (shared_rise.h); `start`: a_0, g_0 the channels' means first.
void impose_neutral_amplitude(Vector& x, bool start) {
  Eigen::VectorXd e = to_eigen(x);
  if (start) {
    start_neutral_amplitude(e, kRiseSlots);
  } else {
    impose_neutral_amplitude(e, kRiseSlots);
  }
  for (int c = 0; c < 3; ++c) {
    x[kNormal + c] = e[kNormal + c];
    x[kGrazingAmplitude + c] = e[kGrazingAmplitude + c];
  }
}

/// A trial point with the tie of this iteration (shared_rise.h: impose_tied_step).
void impose_tied_step(Vector& trial, const Vector& step, const SharedRiseTie& tie, bool bounded) {
  Eigen::VectorXd e = to_eigen(trial);
  impose_tied_step(e, to_eigen(step), tie, kRiseSlots, bounded);
  for (int c = 0; c < 3; ++c) trial[kGrazingAmplitude + c] = e[kGrazingAmplitude + c];
}

}  // namespace

BodyTerm body_term(BodyKind body, double grazing, double cos_i, double cos_o) {
  BodyTerm t;
  if (body == BodyKind::coated) {
    const double qi = fifth(cos_i), qo = fifth(cos_o);
    const double ti = 1.0 - grazing * qi, to = 1.0 - grazing * qo;
    t.factor = ti * to;
    t.slope = -(qi * to + qo * ti);
  } else if (body == BodyKind::shadowed) {
    const double pair = BodyReflection::shadowed_pair(cos_i, cos_o);
    t.factor = 1.0 - grazing * pair;
    t.slope = -pair;
  }
  return t;
}

FitParameters LogRatioModel::to_parameters() const {
  FitParameters p;
  p.rho_d = rho_d;
  p.fresnel_exponent = kSchlickRiseExponent;
  for (int c = 0; c < 3; ++c) {
    p.fresnel_r0[c] = normal[c];
    p.fresnel_rise[c] = grazing_amplitude[c] - normal[c];
  }
  p.body.kind = body;
  p.body.grazing = body != BodyKind::lambert ? grazing : 0.0;
  p.lobes = lobes.empty() ? std::vector<DensityParameters>{ggx_lobe(alpha, alpha, 0.0)} : lobes;
  p.response.tilt_x = tilt_x;
  p.response.tilt_y = tilt_y;
  return p;
}

Rgb LogRatioModel::value(const PreparedSample& s, double fixed_lobe) const {
  const double lobe = fixed_lobe >= 0.0 ? fixed_lobe : ggx_lobe_value(s, alpha);
  const double q = fifth(s.cos_d);
  return channels(body_term(body, grazing, s.k1.z, s.k2.z).factor, lobe, q);
}

Rgb LogRatioModel::channels(double body_factor, double lobe, double q) const {
  Rgb f{};
  for (int c = 0; c < 3; ++c) {
    f[c] = rho_d[c] / kPi * body_factor + lobe * (normal[c] + (grazing_amplitude[c] - normal[c]) * q);
  }
  return f;
}

LogRatioFit fit_log_ratio(const std::vector<PreparedSample>& samples, const std::vector<std::size_t>& use_in,
                          const LogRatioModel& start, const LogRatioSettings& settings) {
  std::vector<std::size_t> use = use_in;
  if (use.empty()) {
    use.resize(samples.size());
    for (std::size_t j = 0; j < samples.size(); ++j) use[j] = j;
  }
  const Bounds bounds = make_bounds(settings);
  Vector x = to_vector(start);
  for (int i = 0; i < kCount; ++i) x[i] = std::clamp(x[i], bounds.lo[i], bounds.hi[i]);
  const bool neutral = settings.neutral_amplitude;
  const bool shared = settings.shared_rise && !neutral;
  if (shared) impose_shared_rise(x, shared_rise_of(to_eigen(x), kRiseSlots), settings.bounded);
  if (neutral) impose_neutral_amplitude(x, true);
  LogRatioFit out;
  double loss = total_loss(samples, use, to_model(x, settings.body), settings);
  double lambda = 1e-3;
  int iteration = 0;
  bool settled = false;
  for (; iteration < settings.max_iterations && !settled && std::isfinite(loss); ++iteration) {
    Matrix jtj;
    Vector jtr;
    normal_equations(samples, use, x, settings, jtj, jtr);
    // A parameter on a bound whose descent direction points out of the box stays there. With a
    // shared rise the equations are the tied ones: b in g_0's place, g_1 and g_2 fixed, and b
    // too while it follows the channel that sets its active bound.
    std::array<bool, kCount> frozen = bounds.fixed;
    Vector lo = bounds.lo, hi = bounds.hi;
    SharedRiseTie tie;
    if (shared) {
      tie = tie_shared_rise(jtj, jtr, x, settings.bounded);
      lo[kGrazingAmplitude] = tie.lo;
      hi[kGrazingAmplitude] = tie.hi;
      frozen[kGrazingAmplitude + 1] = frozen[kGrazingAmplitude + 2] = true;
      if (tie.follows >= 0) frozen[kGrazingAmplitude] = true;
    }
    if (neutral) {
      reduce_to_neutral_amplitude(jtj, jtr);
      for (int c = 1; c < 3; ++c) frozen[kNormal + c] = frozen[kGrazingAmplitude + c] = true;
    }
    const double at_g0 = shared ? tie.rise : x[kGrazingAmplitude];
    for (int i = 0; i < kCount; ++i) {
      const double xi = i == kGrazingAmplitude ? at_g0 : x[i];
      if (xi <= lo[i] && jtr[i] > 0.0) frozen[i] = true;
      if (xi >= hi[i] && jtr[i] < 0.0) frozen[i] = true;
    }
    bool improved = false;
    for (int attempt = 0; attempt < 12 && !improved; ++attempt) {
      Matrix a = jtj;
      Vector b{};
      for (int i = 0; i < kCount; ++i) {
        b[i] = -jtr[i];
        // Marquardt's scaling, with a floor so an unused parameter still has a pivot.
        a[i][i] += lambda * std::max(jtj[i][i], 1e-12);
        if (frozen[i]) {
          for (int k = 0; k < kCount; ++k) a[i][k] = a[k][i] = 0.0;
          a[i][i] = 1.0;
          b[i] = 0.0;
        }
      }
      Vector step{};
      if (!solve(a, b, step)) {
        lambda *= 4.0;
        continue;
      }
      Vector trial = x;
      for (int i = 0; i < kCount; ++i) trial[i] = std::clamp(x[i] + step[i], bounds.lo[i], bounds.hi[i]);
      if (shared) impose_tied_step(trial, step, tie, settings.bounded);
      if (neutral) impose_neutral_amplitude(trial, false);
      const double trial_loss = total_loss(samples, use, to_model(trial, settings.body), settings);
      if (trial_loss < loss) {
        improved = true;
        const double gain = (loss - trial_loss) / std::max(loss, 1e-300);
        x = trial;
        loss = trial_loss;
        lambda = std::max(lambda / 3.0, 1e-9);
        settled = gain < 1e-10;  // the loss no longer moves
      } else {
        lambda *= 4.0;
      }
    }
    settled = settled || !improved;  // no step lowers the loss: a (constrained) minimum
  }
  out.model = to_model(x, settings.body, start.lobes);
  out.iterations = iteration;
  out.converged = settled;
  const double values = 3.0 * static_cast<double>(use.size());
  out.loss = values > 0.0 ? loss / values : 0.0;
  out.valid = std::isfinite(loss);
  return out;
}

}  // namespace brdfmap
