#include "baselines/tabulated_ndf_baseline.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "baselines/baseline_geometry.h"
#include "math/errors.h"

namespace brdfmap::bench {
namespace {

double clamp(double v, double lo, double hi) { return v < lo ? lo : (v > hi ? hi : v); }

/// Bilinear read of a (theta over [0, pi/2]) x (periodic phi over [0, 2 pi)) node table.
double bilinear(const std::vector<double>& nodes, int n_theta, int n_phi, double theta,
                double phi) {
  const double theta_step = kHalfPi / (n_theta - 1);
  const double phi_step = kTwoPi / n_phi;
  // Why: directions exactly at the horizon or beyond rounding must not read past the table.
  const double ti = clamp(theta / theta_step, 0.0, n_theta - 1.0);
  const int i0 = std::min(static_cast<int>(ti), n_theta - 2);
  const double wt = ti - i0;
  const double pj = wrap_angle(phi) / phi_step;
  const int j0 = static_cast<int>(pj) % n_phi;
  const int j1 = (j0 + 1) % n_phi;
  const double wp = pj - std::floor(pj);
  const double* row0 = &nodes[static_cast<std::size_t>(i0) * n_phi];
  const double* row1 = row0 + n_phi;
  return (1.0 - wt) * ((1.0 - wp) * row0[j0] + wp * row0[j1]) +
         wt * ((1.0 - wp) * row1[j0] + wp * row1[j1]);
}

/// Sample geometry in the angles the tables are indexed by.
struct AngularSample {
  double theta_h, phi_h, theta_1, phi_1, theta_2, phi_2;
};

/// Quadrature points of the hemisphere (cell midpoints) with their solid angles.
struct Quadrature {
  std::vector<Vec3> direction;
  std::vector<double> theta, phi, solid_angle;
};

Quadrature make_quadrature(int n_theta, int n_phi) {
  Quadrature q;
  const double d_theta = kHalfPi / n_theta, d_phi = kTwoPi / n_phi;
  for (int i = 0; i < n_theta; ++i) {
    const double a = i * d_theta, b = (i + 1) * d_theta, theta = 0.5 * (a + b);
    for (int j = 0; j < n_phi; ++j) {
      const double phi = (j + 0.5) * d_phi;
      q.direction.push_back(direction_from_spherical(theta, phi));
      q.theta.push_back(theta);
      q.phi.push_back(phi);
      q.solid_angle.push_back((std::cos(a) - std::cos(b)) * d_phi);
    }
  }
  return q;
}

/// Tabulates g (eq. 4) and <h.n> (eq. 2) of the model's current density.
void tabulate_shadowing(TabulatedNdfModel& model, const Quadrature& quadrature) {
  const std::size_t n = quadrature.direction.size();
  std::vector<double> weight(n);
  double mean_cosine = 0.0;
  for (std::size_t q = 0; q < n; ++q) {
    weight[q] = quadrature.solid_angle[q] * bilinear(model.density, model.theta_nodes,
                                                     model.phi_nodes, quadrature.theta[q],
                                                     quadrature.phi[q]);
    mean_cosine += weight[q] * quadrature.direction[q].z;
  }
  model.mean_cosine = mean_cosine;
  model.shadowing.assign(static_cast<std::size_t>(model.shadowing_theta) * model.shadowing_phi,
                         0.0);
  for (int i = 0; i < model.shadowing_theta; ++i) {
    const double theta = i * kHalfPi / (model.shadowing_theta - 1);
    for (int j = 0; j < model.shadowing_phi; ++j) {
      const Vec3 k = direction_from_spherical(theta, j * kTwoPi / model.shadowing_phi);
      double g = 0.0;
      for (std::size_t q = 0; q < n; ++q) {
        const double c = quadrature.direction[q].dot(k);
        if (c > 0.0) g += weight[q] * c;
      }
      model.shadowing[static_cast<std::size_t>(i) * model.shadowing_phi + j] = g;
    }
  }
}

void normalise_density(TabulatedNdfModel& model, const Quadrature& quadrature) {
  tabulate_shadowing(model, quadrature);
  // Why: an all-zero extraction (no specular signal at all) cannot be normalised; keep it.
  if (model.mean_cosine <= 1e-300) return;
  for (double& p : model.density) p /= model.mean_cosine;
  for (double& g : model.shadowing) g /= model.mean_cosine;
  model.mean_cosine = 1.0;
}

/// Fills nodes without any sample weight inside the observed theta_h range; zero beyond it.
void fill_empty_nodes(TabulatedNdfModel& model, const std::vector<double>& weight_sum) {
  const int nt = model.theta_nodes, np = model.phi_nodes;
  const double theta_step = kHalfPi / (nt - 1);
  auto at = [&](int i, int j) -> double& {
    return model.density[static_cast<std::size_t>(i) * np + j];
  };
  auto has = [&](int i, int j) { return weight_sum[static_cast<std::size_t>(i) * np + j] > 0.0; };
  std::vector<bool> ring_has(nt, false);
  for (int i = 0; i < nt; ++i) {
    for (int j = 0; j < np; ++j) ring_has[i] = ring_has[i] || has(i, j);
  }
  // Along phi within a ring: linear between the nearest filled nodes on either side.
  for (int i = 0; i < nt; ++i) {
    if (!ring_has[i]) continue;
    std::vector<double> filled(np);
    for (int j = 0; j < np; ++j) {
      if (has(i, j)) {
        filled[j] = at(i, j);
        continue;
      }
      int left = 1, right = 1;
      while (!has(i, (j - left + np) % np)) ++left;
      while (!has(i, (j + right) % np)) ++right;
      const double a = at(i, (j - left + np) % np), b = at(i, (j + right) % np);
      filled[j] = (a * right + b * left) / (left + right);
    }
    for (int j = 0; j < np; ++j) at(i, j) = filled[j];
  }
  // Whole empty rings: between the nearest filled rings, only inside the observed range.
  for (int i = 0; i < nt; ++i) {
    if (ring_has[i]) continue;
    if (i * theta_step > model.max_observed_theta_h) {
      for (int j = 0; j < np; ++j) at(i, j) = 0.0;
      continue;
    }
    int below = i - 1, above = i + 1;
    while (below >= 0 && !ring_has[below]) --below;
    while (above < nt && !ring_has[above]) ++above;
    for (int j = 0; j < np; ++j) {
      if (below >= 0 && above < nt) {
        at(i, j) = (at(below, j) * (above - i) + at(above, j) * (i - below)) / (above - below);
      } else {
        at(i, j) = below >= 0 ? at(below, j) : (above < nt ? at(above, j) : 0.0);
      }
    }
  }
}

struct Extraction {
  TabulatedNdfModel model;
  double cost = 0.0;
};

/// Power iteration for one r0, then the per-channel refit of rho_d and k_s.
Extraction extract(const std::vector<PreparedSample>& samples,
                   const std::vector<AngularSample>& angles, const Rgb& rho_d, double r0,
                   const TabulatedNdfModel& layout, const TabulatedNdfOptions& options,
                   const Quadrature& quadrature) {
  TabulatedNdfModel model = layout;
  model.r0 = r0;
  model.density.assign(static_cast<std::size_t>(model.theta_nodes) * model.phi_nodes, 1.0);
  normalise_density(model, quadrature);
  const double rho_d_mean = channel_mean(rho_d);
  const int nt = model.theta_nodes, np = model.phi_nodes;
  const double theta_step = kHalfPi / (nt - 1), phi_step = kTwoPi / np;
  std::vector<double> sum(model.density.size()), weight_sum(model.density.size());
  for (int it = 0; it < options.iterations; ++it) {
    std::fill(sum.begin(), sum.end(), 0.0);
    std::fill(weight_sum.begin(), weight_sum.end(), 0.0);
    for (std::size_t s = 0; s < samples.size(); ++s) {
      const AngularSample& a = angles[s];
      const double g1 = model.shadowing_at(a.theta_1, a.phi_1);
      const double g2 = model.shadowing_at(a.theta_2, a.phi_2);
      const double fresnel = schlick_fresnel(r0, samples[s].cos_k_h);
      const double specular = channel_mean(samples[s].value) - rho_d_mean / kPi;
      const double estimate = specular * 4.0 * g1 * g2 / (model.mean_cosine * fresnel);
      const double ti = clamp(a.theta_h / theta_step, 0.0, nt - 1.0);
      const int i0 = std::min(static_cast<int>(ti), nt - 2);
      const double wt = ti - i0;
      const double pj = a.phi_h / phi_step;
      const int j0 = static_cast<int>(pj) % np, j1 = (j0 + 1) % np;
      const double wp = pj - std::floor(pj);
      const std::size_t n00 = static_cast<std::size_t>(i0) * np + j0;
      const std::size_t n01 = static_cast<std::size_t>(i0) * np + j1;
      const std::size_t n10 = n00 + np, n11 = n01 + np;
      const double w00 = (1 - wt) * (1 - wp), w01 = (1 - wt) * wp, w10 = wt * (1 - wp),
                   w11 = wt * wp;
      sum[n00] += w00 * estimate; weight_sum[n00] += w00;
      sum[n01] += w01 * estimate; weight_sum[n01] += w01;
      sum[n10] += w10 * estimate; weight_sum[n10] += w10;
      sum[n11] += w11 * estimate; weight_sum[n11] += w11;
    }
    for (std::size_t n = 0; n < sum.size(); ++n) {
      // Why: a density is non-negative; noise and an over-estimated diffuse give negatives.
      model.density[n] = weight_sum[n] > 0.0 ? std::max(0.0, sum[n] / weight_sum[n]) : 0.0;
    }
    fill_empty_nodes(model, weight_sum);
    normalise_density(model, quadrature);
  }
  // Refit rho_d and k_s per channel with the shape fixed (cos^2-weighted, non-negative).
  std::vector<double> shape(samples.size()), weight(samples.size()), value(samples.size());
  for (std::size_t s = 0; s < samples.size(); ++s) {
    const AngularSample& a = angles[s];
    const double g1 = std::max(model.shadowing_at(a.theta_1, a.phi_1), 1e-9);
    const double g2 = std::max(model.shadowing_at(a.theta_2, a.phi_2), 1e-9);
    shape[s] = model.density_at(a.theta_h, a.phi_h) * model.mean_cosine *
               schlick_fresnel(r0, samples[s].cos_k_h) / (4.0 * g1 * g2);
    weight[s] = samples[s].cos_theta_i * samples[s].cos_theta_i;
  }
  Extraction out;
  for (int c = 0; c < 3; ++c) {
    for (std::size_t s = 0; s < samples.size(); ++s) value[s] = samples[s].value[c];
    const NonNegativePair pair = fit_non_negative_pair(shape, value, weight);
    model.rho_d[c] = pair.a * kPi;
    model.k_s[c] = pair.b;
    for (std::size_t s = 0; s < samples.size(); ++s) {
      const double r = pair.a + pair.b * shape[s] - value[s];
      out.cost += weight[s] * r * r;
    }
  }
  out.model = std::move(model);
  return out;
}

}  // namespace

double TabulatedNdfModel::density_at(double theta_h, double phi_h) const {
  return bilinear(density, theta_nodes, phi_nodes, theta_h, phi_h);
}

double TabulatedNdfModel::shadowing_at(double theta_k, double phi_k) const {
  return bilinear(shadowing, shadowing_theta, shadowing_phi, theta_k, phi_k);
}

std::optional<Rgb> TabulatedNdfBrdf::evaluate(const Vec3& k1, const Vec3& k2) const {
  if (k1.z <= 0.0 || k2.z <= 0.0) return Rgb{0.0, 0.0, 0.0};
  const Vec3 h = half_vector(k1, k2);
  const Spherical sh = spherical_from_direction(h);
  const Spherical s1 = spherical_from_direction(k1);
  const Spherical s2 = spherical_from_direction(k2);
  // Why: g gets small near grazing (docs/method.md section 1); guard the division.
  const double floor = 1e-9 * model_.mean_cosine;
  const double g1 = std::max(model_.shadowing_at(s1.theta, s1.phi), floor);
  const double g2 = std::max(model_.shadowing_at(s2.theta, s2.phi), floor);
  const double shape = model_.density_at(sh.theta, sh.phi) * model_.mean_cosine *
                       schlick_fresnel(model_.r0, k1.dot(h)) / (4.0 * g1 * g2);
  Rgb out;
  for (int c = 0; c < 3; ++c) out[c] = model_.rho_d[c] / kPi + model_.k_s[c] * shape;
  return out;
}

TabulatedNdfModel fit_tabulated_ndf(const BrdfTable& table, const TabulatedNdfOptions& options) {
  if (options.theta_nodes < 3 || options.phi_nodes < 4 || options.shadowing_theta < 3 ||
      options.shadowing_phi < 4 || options.iterations < 1 || options.r0_grid.empty()) {
    throw InvalidArgument(
        "fit_tabulated_ndf: expected theta_nodes >= 3, phi_nodes >= 4, shadowing_theta >= 3, "
        "shadowing_phi >= 4, iterations >= 1 and a non-empty r0_grid");
  }
  const std::vector<PreparedSample> samples = prepare_samples(table);
  std::vector<AngularSample> angles(samples.size());
  TabulatedNdfModel layout;
  layout.theta_nodes = options.theta_nodes;
  layout.phi_nodes = options.phi_nodes;
  layout.shadowing_theta = options.shadowing_theta;
  layout.shadowing_phi = options.shadowing_phi;
  for (std::size_t s = 0; s < samples.size(); ++s) {
    const Spherical h = spherical_from_direction(samples[s].h);
    const Spherical a = spherical_from_direction(samples[s].k1);
    const Spherical b = spherical_from_direction(samples[s].k2);
    angles[s] = {h.theta, h.phi, a.theta, a.phi, b.theta, b.phi};
    layout.max_observed_theta_h = std::max(layout.max_observed_theta_h, h.theta);
  }
  const Quadrature quadrature = make_quadrature(2 * (options.theta_nodes - 1), options.phi_nodes);

  // Initial diffuse albedo: pi times the 10th percentile per channel.
  Rgb rho_d{0.0, 0.0, 0.0};
  std::vector<double> values(samples.size());
  for (int c = 0; c < 3; ++c) {
    for (std::size_t s = 0; s < samples.size(); ++s) values[s] = samples[s].value[c];
    const std::size_t k = values.size() / 10;
    std::nth_element(values.begin(), values.begin() + static_cast<std::ptrdiff_t>(k), values.end());
    rho_d[c] = std::max(0.0, values[k]) * kPi;
  }
  Extraction best;
  best.cost = std::numeric_limits<double>::infinity();
  for (double r0 : options.r0_grid) {
    Extraction e = extract(samples, angles, rho_d, r0, layout, options, quadrature);
    if (e.cost < best.cost) best = std::move(e);
  }
  // Second pass with the refitted diffuse albedo and the winning r0.
  Extraction second =
      extract(samples, angles, best.model.rho_d, best.model.r0, layout, options, quadrature);
  if (second.cost < best.cost) best = std::move(second);
  return best.model;
}

}  // namespace brdfmap::bench
