// The semi-parametric profile fitted by the log ratio (log_ratio_profile.h).
#include "fit/log_ratio_profile.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

#include <Eigen/Cholesky>
#include <Eigen/Core>

#include "math/double_pair.h"
#include "math/errors.h"
#include "model/fitted_brdf.h"
#include "model/microfacet_density.h"
#include "fit/response_samples.h"
#include "fit/shared_rise.h"

namespace brdfmap {

namespace {

// Softmax logits stay within +-kLogitBound: a weight e^-60 of the largest is zero for any
// purpose, and the bound keeps every step finite.
constexpr double kLogitBound = 30.0;

/// The layout of the parameter vector: the P logits, then s, rho_d (3), a (3), g (3).
struct Layout {
  int pairs = 0;
  int grazing() const { return pairs; }
  int rho_d(int c) const { return pairs + 1 + c; }
  int normal(int c) const { return pairs + 4 + c; }
  int grazing_amplitude(int c) const { return pairs + 7 + c; }
  int size() const { return pairs + 10; }
};

std::vector<double> softmax(const Eigen::VectorXd& x, int pairs) {
  double top = -std::numeric_limits<double>::infinity();
  for (int p = 0; p < pairs; ++p) top = std::max(top, x[p]);
  std::vector<double> w(static_cast<std::size_t>(pairs));
  double sum = 0.0;
  for (int p = 0; p < pairs; ++p) sum += (w[static_cast<std::size_t>(p)] = std::exp(x[p] - top));
  for (double& v : w) v /= sum;
  return w;
}

/// What the fit holds fixed within one round: per used sample (position k in `use`, so a large
/// table thinned for the fit costs only its fitted rows) the density of each component pair
/// (p_p(h), linear pieces of p) and the normalising factor <h.n> / (4 g(k1) g(k2)) of the
/// round's density.
struct RoundTerms {
  std::vector<double> pair_density;  ///< position-major: [k * pairs + p]
  std::vector<double> normaliser;    ///< per position
  /// The pairs' densities at the response's nodes of spread samples ([q * pairs + p], q the
  /// node's index in ResponseSamples::nodes): they do not change from round to round.
  std::vector<double> node_pair_density;
};

/// The lobe's parameters at unit amplitude (rho_d 0, F = 1): FittedBrdf's specular part is then K.
FitParameters unit_lobe(const DensityParameters& lobe) {
  FitParameters unit;
  unit.rho_d = {0.0, 0.0, 0.0};
  unit.fresnel_r0 = {1.0, 1.0, 1.0};
  unit.fresnel_rise = {0.0, 0.0, 0.0};
  unit.lobes = {lobe};
  return unit;
}

RoundTerms round_terms(const std::vector<PreparedSample>& samples, const std::vector<std::size_t>& use,
                       double alpha, const std::vector<double>& weights, const RoundTerms* previous,
                       const ResponseSamples* response) {
  const int pairs = static_cast<int>(weights.size());
  RoundTerms t;
  t.normaliser.assign(use.size(), 0.0);
  std::vector<MicrofacetDensity> pair_densities;
  pair_densities.reserve(static_cast<std::size_t>(pairs));
  for (int p = 0; p < pairs && (previous == nullptr || (response != nullptr && previous->node_pair_density.empty())); ++p) {
    std::vector<double> one(weights.size(), 0.0);
    one[static_cast<std::size_t>(p)] = 1.0;
    pair_densities.emplace_back(symmetric_profile_lobe(alpha, one), DensityLookups::exact);
  }
  if (previous != nullptr) {
    t.pair_density = previous->pair_density;
  } else {
    t.pair_density.assign(use.size() * static_cast<std::size_t>(pairs), 0.0);
    for (int p = 0; p < pairs; ++p) {
      for (std::size_t k = 0; k < use.size(); ++k) {
        t.pair_density[k * pairs + p] = pair_densities[static_cast<std::size_t>(p)].evaluate(samples[use[k]].h);
      }
    }
  }
  const FittedBrdf lobe(unit_lobe(symmetric_profile_lobe(alpha, weights)));
  // <h.n> / (4 g g) over the round's density at one pair of directions.
  auto normaliser = [&](const PreparedSample& s, const double* pair_density) {
    double density = 0.0;
    for (int p = 0; p < pairs; ++p) density += weights[static_cast<std::size_t>(p)] * pair_density[p];
    const double factor = lobe.specular(s.k1, s.k2)[0];
    return density > 0.0 && std::isfinite(factor) ? factor / density : 0.0;
  };
  const bool nodes_known = previous != nullptr && !previous->node_pair_density.empty();
  if (response != nullptr) {
    t.node_pair_density = nodes_known ? previous->node_pair_density
                                      : std::vector<double>(response->nodes.size() * static_cast<std::size_t>(pairs), 0.0);
  }
  for (std::size_t k = 0; k < use.size(); ++k) {
    const std::size_t j = use[k];
    if (response == nullptr || !response->spread(j)) {
      t.normaliser[k] = normaliser(samples[j], &t.pair_density[k * pairs]);
      continue;
    }
    // A spread sample: each pair's lobe read through the nodes (normaliser 1, the pair terms
    // carry the nodes' normalisers), so the lobe stays linear in the weights.
    for (int p = 0; p < pairs; ++p) t.pair_density[k * pairs + p] = 0.0;
    for (std::size_t q = response->first[j]; q < response->first[j + 1]; ++q) {
      const PreparedSample& node = response->nodes[q];
      double* node_density = &t.node_pair_density[q * static_cast<std::size_t>(pairs)];
      if (!nodes_known) {
        for (int p = 0; p < pairs; ++p) node_density[p] = pair_densities[static_cast<std::size_t>(p)].evaluate(node.h);
      }
      const double n = normaliser(node, node_density);
      for (int p = 0; p < pairs; ++p) t.pair_density[k * pairs + p] += response->weight[q] * n * node_density[p];
    }
    t.normaliser[k] = 1.0;
  }
  return t;
}

/// The pair count of the default profile (ProfileFitSettings: 16 components): the per-value
/// loops below are compiled for it (they unroll) and for any count at run time.
constexpr int kDefaultPairs = 8;

struct Evaluation {
  double lobe = 0.0;       ///< K at unit amplitude
  double body = 1.0;       ///< the body factor
  double body_slope = 0.0; ///< its derivative in s (coated, shadowed)
  double rise = 0.0;       ///< (1 - k1.h)^5
};

/// `kPairs` as for add_value_term.
template <int kPairs>
Evaluation evaluate(const PreparedSample& s, std::size_t k, const std::vector<double>& w, const RoundTerms& t,
                    BodyKind body, double grazing) {
  Evaluation e;
  const int pairs = kPairs > 0 ? kPairs : static_cast<int>(w.size());
  double density = 0.0;
  for (int p = 0; p < pairs; ++p) density += w[static_cast<std::size_t>(p)] * t.pair_density[k * pairs + p];
  e.lobe = t.normaliser[k] * density;
  e.rise = rise_term(s.cos_d, kSchlickRiseExponent);
  const BodyTerm term = body_term(body, grazing, s.k1.z, s.k2.z);
  e.body = term.factor;
  e.body_slope = term.slope;
  return e;
}

/// rho_d / pi of each channel at x (what channel_value multiplies the body factor by), once per
/// pass over the values instead of once per value.
std::array<double, 3> diffuse_of(const Eigen::VectorXd& x, const Layout& l) {
  return {x[l.rho_d(0)] / kPi, x[l.rho_d(1)] / kPi, x[l.rho_d(2)] / kPi};
}

/// The model's value in channel c; `diffuse` = diffuse_of(x, l).
double channel_value(const Evaluation& e, const Eigen::VectorXd& x, const Layout& l, int c,
                     const std::array<double, 3>& diffuse) {
  const double a = x[l.normal(c)], g = x[l.grazing_amplitude(c)];
  return diffuse[static_cast<std::size_t>(c)] * e.body + e.lobe * (a + (g - a) * e.rise);
}

/// `kPairs` as for add_value_term.
template <int kPairs>
double total_loss_with(const std::vector<PreparedSample>& samples, const std::vector<std::size_t>& use,
                  const Eigen::VectorXd& x, const Layout& l, const RoundTerms& t, const LogRatioSettings& settings) {
  const std::vector<double> w = softmax(x, l.pairs);
  const std::array<double, 3> diffuse = diffuse_of(x, l);
  double sum = 0.0;
  for (std::size_t k = 0; k < use.size(); ++k) {
    const PreparedSample& s = samples[use[k]];
    const Evaluation e = evaluate<kPairs>(s, k, w, t, settings.body, x[l.grazing()]);
    for (int c = 0; c < 3; ++c) {
      sum += robust_rho(settings.loss, log_ratio(channel_value(e, x, l, c, diffuse), s.value[c], settings.epsilon),
                        settings.delta);
    }
  }
  return std::isfinite(sum) ? sum : std::numeric_limits<double>::infinity();
}

double total_loss(const std::vector<PreparedSample>& samples, const std::vector<std::size_t>& use,
                  const Eigen::VectorXd& x, const Layout& l, const RoundTerms& t, const LogRatioSettings& settings) {
  return l.pairs == kDefaultPairs ? total_loss_with<kDefaultPairs>(samples, use, x, l, t, settings)
                                  : total_loss_with<0>(samples, use, x, l, t, settings);
}

/// Adds one value's term to the normal equations: jtr += weight r d and the lower triangle of
/// jtj += weight d d^T, where d is the value's gradient, nonzero only at the logits, the body's
/// grazing parameter (positions 0..pairs, `shared`) and the value's channel's rho_d, a and g
/// (`own`, at `own_index`). The other channels' entries of d are exactly zero, and a zero term
/// leaves every sum as it was, so only the nonzero ones are added: the same sums, term for term
/// in the same order, as the dense rank-1 update (jtj(i, j) += (weight d_j) d_i), at a third of
/// its cost (the update was a sixth of a log-ratio fit's time).
/// `kPairs` > 0: the pair count fixed at compile time (the loops unroll: this runs for every value
/// in every iteration); 0: `pairs` at run time.
template <int kPairs>
void add_value_term(const double* shared, const std::array<double, 3>& own, const std::array<int, 3>& own_index,
                    int pairs, double weight, double r, Eigen::MatrixXd& jtj, Eigen::VectorXd& jtr) {
  const int m = (kPairs > 0 ? kPairs : pairs) + 1;
  const double weight_r = weight * r;
  double* right = jtr.data();
  if constexpr (kPairs > 0) {
    // Two entries per instruction where they are consecutive (math/double_pair.h: each lane
    // rounds as the scalar update would, and every entry is updated once per value).
    const DoublePair wr{weight_r, weight_r};
    int i = 0;
#pragma GCC unroll 16
    for (; i + 1 < m; i += 2) store_pair(right + i, load_pair(right + i) + wr * load_pair(shared + i));
    for (; i < m; ++i) right[i] += weight_r * shared[i];
  } else {
    for (int i = 0; i < m; ++i) right[i] += weight_r * shared[i];
  }
  for (int i = 0; i < 3; ++i) right[own_index[i]] += weight_r * own[static_cast<std::size_t>(i)];
  // The channel's three entries are a column's rows own_index[0] + 0, 3, 6 (Layout); with
  // kPairs fixed the column stride (pairs + 10) is too, and the loops unroll to fixed offsets.
  double* a = jtj.data();
  const Eigen::Index stride = kPairs > 0 ? kPairs + 10 : jtj.outerStride();
  const int first = own_index[0];
#pragma GCC unroll 16
  for (int j = 0; j < m; ++j) {
    const double t = weight * shared[j];
    double* column = a + stride * j;
    if constexpr (kPairs > 0) {
      const DoublePair tt{t, t};
      int i = j;
#pragma GCC unroll 16
      for (; i + 1 < m; i += 2) store_pair(column + i, load_pair(column + i) + tt * load_pair(shared + i));
      if (i < m) column[i] += t * shared[i];
    } else {
      for (int i = j; i < m; ++i) column[i] += t * shared[i];
    }
    double* rows = column + first;
    rows[0] += t * own[0];
    rows[3] += t * own[1];
    rows[6] += t * own[2];
  }
  for (int j = 0; j < 3; ++j) {
    const double t = weight * own[static_cast<std::size_t>(j)];
    double* rows = a + stride * (first + 3 * j) + first;
    for (int i = j; i < 3; ++i) rows[3 * i] += t * own[static_cast<std::size_t>(i)];
  }
}

/// `kPairs` as for add_value_term.
template <int kPairs>
void normal_equations(const std::vector<PreparedSample>& samples, const std::vector<std::size_t>& use,
                      const Eigen::VectorXd& x, const Layout& l, const RoundTerms& t,
                      const LogRatioSettings& settings, Eigen::MatrixXd& jtj, Eigen::VectorXd& jtr) {
  const int n = l.size();
  const int pairs = kPairs > 0 ? kPairs : l.pairs;
  jtj.setZero(n, n);
  jtr.setZero(n);
  const std::vector<double> w = softmax(x, l.pairs);
  const std::array<double, 3> diffuse = diffuse_of(x, l);
  // The gradient's nonzero entries (add_value_term); d, the whole gradient, only for a
  // non-finite one, whose products with the zeros are not zero (NaN): the dense update then.
  std::vector<double> shared(static_cast<std::size_t>(pairs + 1));
  Eigen::VectorXd d(n);
  for (std::size_t k = 0; k < use.size(); ++k) {
    const PreparedSample& s = samples[use[k]];
    const Evaluation e = evaluate<kPairs>(s, k, w, t, settings.body, x[l.grazing()]);
    const double density = e.lobe / std::max(t.normaliser[k], 1e-300);
    const double body_over_pi = e.body / kPi;
    for (int c = 0; c < 3; ++c) {
      const double a = x[l.normal(c)], g = x[l.grazing_amplitude(c)];
      const double amplitude = a + (g - a) * e.rise;
      const double f = channel_value(e, x, l, c, diffuse);
      const double denominator = std::max(f, 0.0) + settings.epsilon;
      const double r = log_ratio(f, s.value[c], settings.epsilon);
      const double weight = robust_weight(settings.loss, r, settings.delta);
      // d lobe / d eta_p = normaliser w_p (p_p - p): the softmax keeps the weights on the simplex.
      bool finite = true;
      int pair = 0;
      if constexpr (kPairs > 0) {
        // Two pairs per instruction (math/double_pair.h), each lane the scalar expression's
        // operations in its order: ((amplitude normaliser) w_p (p_p - p)) / denominator.
        const double scaled = amplitude * t.normaliser[k];
        const DoublePair scale{scaled, scaled}, lobe{density, density}, below{denominator, denominator};
        const double* pair_density = &t.pair_density[k * pairs];
#pragma GCC unroll 8
        for (; pair + 1 < pairs; pair += 2) {
          store_pair(&shared[static_cast<std::size_t>(pair)], scale * load_pair(&w[static_cast<std::size_t>(pair)]) *
                                                                  (load_pair(pair_density + pair) - lobe) / below);
        }
      }
      for (; pair < pairs; ++pair) {
        const double wp = w[static_cast<std::size_t>(pair)];
        shared[static_cast<std::size_t>(pair)] =
            amplitude * t.normaliser[k] * wp * (t.pair_density[k * pairs + pair] - density) / denominator;
      }
      for (int q = 0; q < pairs; ++q) finite = finite && std::isfinite(shared[static_cast<std::size_t>(q)]);
      shared[static_cast<std::size_t>(l.grazing())] = diffuse[static_cast<std::size_t>(c)] * e.body_slope / denominator;
      const std::array<double, 3> own = {body_over_pi / denominator, e.lobe * (1.0 - e.rise) / denominator,
                                         e.lobe * e.rise / denominator};
      const std::array<int, 3> own_index = {l.rho_d(c), l.normal(c), l.grazing_amplitude(c)};
      finite = finite && std::isfinite(shared[static_cast<std::size_t>(l.grazing())]) && std::isfinite(own[0]) &&
               std::isfinite(own[1]) && std::isfinite(own[2]) && std::isfinite(weight) && std::isfinite(r);
      if (finite) {
        add_value_term<kPairs>(shared.data(), own, own_index, pairs, weight, r, jtj, jtr);
        continue;
      }
      d.setZero();
      for (int p = 0; p <= pairs; ++p) d[p] = shared[static_cast<std::size_t>(p)];
      for (int i = 0; i < 3; ++i) d[own_index[static_cast<std::size_t>(i)]] = own[static_cast<std::size_t>(i)];
      jtr.noalias() += weight * r * d;
      jtj.selfadjointView<Eigen::Lower>().rankUpdate(d, weight);
    }
  }
  jtj = jtj.selfadjointView<Eigen::Lower>();
}

struct Box {
  Eigen::VectorXd lo, hi;
  std::vector<bool> fixed;
};

Box make_box(const Layout& l, const LogRatioSettings& settings) {
  Box b;
  b.lo = Eigen::VectorXd::Constant(l.size(), -kLogitBound);
  b.hi = Eigen::VectorXd::Constant(l.size(), kLogitBound);
  b.fixed.assign(static_cast<std::size_t>(l.size()), false);
  b.lo[l.grazing()] = 0.0;
  b.hi[l.grazing()] = settings.body != BodyKind::lambert ? 1.0 : 0.0;
  b.fixed[static_cast<std::size_t>(l.grazing())] = settings.body == BodyKind::lambert;
  const double amplitude_max = settings.bounded ? 1.0 : std::numeric_limits<double>::infinity();
  for (int c = 0; c < 3; ++c) {
    b.lo[l.rho_d(c)] = settings.rho_d_floor[c];
    b.hi[l.rho_d(c)] = std::max(settings.rho_d_ceiling, settings.rho_d_floor[c]);
    b.lo[l.normal(c)] = b.lo[l.grazing_amplitude(c)] = 0.0;
    b.hi[l.normal(c)] = b.hi[l.grazing_amplitude(c)] = amplitude_max;
  }
  return b;
}

/// Levenberg-Marquardt with steps projected onto the box, on one round's fixed terms. Returns
/// the loss at the end; `settled` whether no step lowered it further.
double minimise(const std::vector<PreparedSample>& samples, const std::vector<std::size_t>& use, Eigen::VectorXd& x,
                const Layout& l, const RoundTerms& t, const LogRatioSettings& settings, const Box& box,
                int max_iterations, bool& settled, int& iterations) {
  double loss = total_loss(samples, use, x, l, t, settings);
  double lambda = 1e-3;
  settled = false;
  const int n = l.size();
  for (int iteration = 0; iteration < max_iterations && !settled && std::isfinite(loss); ++iteration, ++iterations) {
    Eigen::MatrixXd jtj;
    Eigen::VectorXd jtr;
    if (l.pairs == kDefaultPairs) {
      normal_equations<kDefaultPairs>(samples, use, x, l, t, settings, jtj, jtr);
    } else {
      normal_equations<0>(samples, use, x, l, t, settings, jtj, jtr);
    }
    std::vector<bool> frozen = box.fixed;
    // With a shared rise the equations are the tied ones (shared_rise.h): b in g_0's place,
    // g_1 and g_2 fixed, and b too while it follows the channel that sets its active bound.
    const RiseSlots slots{l.normal(0), l.grazing_amplitude(0)};
    const bool neutral = settings.neutral_amplitude;
    const bool shared = settings.shared_rise && !neutral;
    Eigen::VectorXd lo = box.lo, hi = box.hi, at = x;
    SharedRiseTie tie;
    if (shared) {
      tie = tie_shared_rise(jtj, jtr, x, slots, settings.bounded);
      at[slots.grazing] = tie.rise;
      lo[slots.grazing] = tie.lo;
      hi[slots.grazing] = tie.hi;
      frozen[static_cast<std::size_t>(slots.grazing + 1)] = frozen[static_cast<std::size_t>(slots.grazing + 2)] = true;
      if (tie.follows >= 0) frozen[static_cast<std::size_t>(slots.grazing)] = true;
    }
    if (neutral) {
      reduce_to_neutral_amplitude(jtj, jtr, slots);
      for (int c = 1; c < 3; ++c) {
        frozen[static_cast<std::size_t>(slots.normal + c)] = frozen[static_cast<std::size_t>(slots.grazing + c)] = true;
      }
    }
    for (int i = 0; i < n; ++i) {
      if (at[i] <= lo[i] && jtr[i] > 0.0) frozen[static_cast<std::size_t>(i)] = true;
      if (at[i] >= hi[i] && jtr[i] < 0.0) frozen[static_cast<std::size_t>(i)] = true;
    }
    bool improved = false;
    for (int attempt = 0; attempt < 12 && !improved; ++attempt) {
      Eigen::MatrixXd a = jtj;
      Eigen::VectorXd b = -jtr;
      for (int i = 0; i < n; ++i) {
        a(i, i) += lambda * std::max(jtj(i, i), 1e-12);
        if (frozen[static_cast<std::size_t>(i)]) {
          a.row(i).setZero();
          a.col(i).setZero();
          a(i, i) = 1.0;
          b[i] = 0.0;
        }
      }
      const Eigen::LDLT<Eigen::MatrixXd> solver(a);
      if (solver.info() != Eigen::Success) {
        lambda *= 4.0;
        continue;
      }
      const Eigen::VectorXd step = solver.solve(b);
      Eigen::VectorXd trial = (x + step).cwiseMax(box.lo).cwiseMin(box.hi);
      if (shared) impose_tied_step(trial, step, tie, slots, settings.bounded);
      if (neutral) impose_neutral_amplitude(trial, slots);
      const double trial_loss = step.allFinite() ? total_loss(samples, use, trial, l, t, settings)
                                                 : std::numeric_limits<double>::infinity();
      if (trial_loss < loss) {
        improved = true;
        settled = (loss - trial_loss) / std::max(loss, 1e-300) < 1e-10;
        x = trial;
        loss = trial_loss;
        lambda = std::max(lambda / 3.0, 1e-9);
      } else {
        lambda *= 4.0;
      }
    }
    settled = settled || !improved;
  }
  return loss;
}

/// Start weights: the pairs' mixture drawn through GGX's profile u = 1 - zeta^2 at the pairs'
/// means (a smooth bump of the right width; the fit reshapes it).
std::vector<double> ggx_like_weights(int components) {
  const double spacing = 2.0 / (components + 1);
  std::vector<double> w(static_cast<std::size_t>(components / 2));
  double sum = 0.0;
  for (int p = 0; p < components / 2; ++p) {
    const double mean = -1.0 + spacing * (p + 1);
    sum += (w[static_cast<std::size_t>(p)] = std::max(1.0 - mean * mean, 1e-3));
  }
  for (double& v : w) v /= sum;
  return w;
}

}  // namespace

DensityParameters symmetric_profile_lobe(double alpha, const std::vector<double>& pair_weights) {
  const int pairs = static_cast<int>(pair_weights.size());
  if (pairs < 1) throw InvalidArgument("symmetric_profile_lobe: at least one pair of components");
  const int components = 2 * pairs;
  DensityParameters p = ggx_lobe(alpha, alpha, 0.0);
  p.profile = ProfileShape::mixture;
  p.u.spacing = 2.0 / (components + 1);
  p.u.offset = -1.0;  // means -1 + spacing k, k = 1..K: symmetric about 0, inside (-1, 1)
  p.u.period = 0.0;
  p.u.weights.assign(static_cast<std::size_t>(components), 0.0);
  for (int q = 0; q < pairs; ++q) {
    const double half = 0.5 * pair_weights[static_cast<std::size_t>(q)];
    p.u.weights[static_cast<std::size_t>(q)] += half;
    p.u.weights[static_cast<std::size_t>(components - 1 - q)] += half;
  }
  return p;
}

LogRatioFit fit_log_ratio_profile(const std::vector<PreparedSample>& samples, const std::vector<std::size_t>& use_in,
                                  const LogRatioModel& start, const LogRatioSettings& settings,
                                  const ProfileFitSettings& profile) {
  if (profile.components < 2 || profile.components % 2 != 0) {
    throw InvalidArgument("fit_log_ratio_profile: components must be even and at least 2");
  }
  std::vector<std::size_t> use = use_in;
  if (use.empty()) {
    use.resize(samples.size());
    for (std::size_t j = 0; j < samples.size(); ++j) use[j] = j;
  }
  Layout l;
  l.pairs = profile.components / 2;
  LogRatioSettings body_settings = settings;
  body_settings.body = start.body;
  const Box box = make_box(l, body_settings);
  Eigen::VectorXd x(l.size());
  std::vector<double> weights = ggx_like_weights(profile.components);
  // A start that already is such a profile (a refit of a fitted candidate) starts from its weights.
  if (start.lobes.size() == 1 && start.lobes[0].profile == ProfileShape::mixture &&
      start.lobes[0].u.weights.size() == static_cast<std::size_t>(profile.components)) {
    const std::vector<double>& u = start.lobes[0].u.weights;
    for (int p = 0; p < l.pairs; ++p) {
      weights[static_cast<std::size_t>(p)] =
          std::max(u[static_cast<std::size_t>(p)] + u[static_cast<std::size_t>(profile.components - 1 - p)], 1e-12);
    }
  }
  for (int p = 0; p < l.pairs; ++p) x[p] = std::log(weights[static_cast<std::size_t>(p)]);
  x[l.grazing()] = start.body != BodyKind::lambert ? start.grazing : 0.0;
  for (int c = 0; c < 3; ++c) {
    x[l.rho_d(c)] = start.rho_d[c];
    x[l.normal(c)] = start.normal[c];
    x[l.grazing_amplitude(c)] = start.grazing_amplitude[c];
  }
  x = x.cwiseMax(box.lo).cwiseMin(box.hi);
  const RiseSlots slots{l.normal(0), l.grazing_amplitude(0)};
  if (settings.neutral_amplitude) {
    start_neutral_amplitude(x, slots);
  } else if (settings.shared_rise) {
    impose_shared_rise(x, shared_rise_of(x, slots), slots, settings.bounded);
  }
  LogRatioFit out;
  RoundTerms terms;
  double loss = std::numeric_limits<double>::infinity();
  bool settled = false;
  for (int round = 0; round < profile.rounds; ++round) {
    terms = round_terms(samples, use, start.alpha, softmax(x, l.pairs), round == 0 ? nullptr : &terms, settings.response);
    loss = minimise(samples, use, x, l, terms, body_settings, box, profile.max_iterations, settled, out.iterations);
  }
  weights = softmax(x, l.pairs);
  LogRatioModel& m = out.model;
  m.alpha = start.alpha;
  m.body = start.body;
  m.grazing = start.body != BodyKind::lambert ? x[l.grazing()] : 0.0;
  for (int c = 0; c < 3; ++c) {
    m.rho_d[c] = x[l.rho_d(c)];
    m.normal[c] = x[l.normal(c)];
    m.grazing_amplitude[c] = x[l.grazing_amplitude(c)];
  }
  m.lobes = {symmetric_profile_lobe(start.alpha, weights)};
  const double values = 3.0 * static_cast<double>(use.size());
  out.loss = values > 0.0 ? loss / values : 0.0;
  out.converged = settled;
  out.valid = std::isfinite(loss);
  return out;
}

}  // namespace brdfmap
