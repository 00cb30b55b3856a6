// Ellipse search for the elliptical density form.
#include "fit/lobe_axes.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <functional>

#include "math/double_pair.h"
#include "math/equal_directions.h"
#include "math/errors.h"
#include "math/golden_section.h"

namespace brdfmap {

namespace {

// Bins of t for the unexplained-variance criterion: fine enough to follow a lobe profile,
// coarse enough that a bin holds many estimates of a UTIA table or a goniometer scan.
constexpr int kProfileBins = 64;
// Half vectors within 5 degrees of the horizon are left out (as the observed distribution does).
const double kMinHalfVectorZ = std::cos(degrees_to_radians(85.0));
// The scale puts the profile's half maximum at this s (see the file comment): sqrt(2) - 1,
// where a GGX lobe of roughness alpha falls to half its peak.
constexpr double kHalfMaximumS = 0.41421356237309503;
// Scales are kept in [1e-3, 10]: below, a lobe is narrower than any measurement resolves;
// above, it is flat over the hemisphere and the scale no longer matters.
constexpr double kMinAlpha = 1e-3;
constexpr double kMaxAlpha = 10.0;
// Largest anisotropy searched: |log(alpha_x / alpha_y)| <= 4 (a ratio of 55).
constexpr double kMaxLogRatio = 4.0;

/// The estimates grouped by half vector (math/equal_directions.h): estimates at one h share t,
/// so each criterion evaluation takes one logarithm per group.
struct Estimates {
  // Per group: h as three arrays (the ellipse's loop over them then runs two groups per
  // instruction; a Vec3 array interleaves them).
  std::vector<double> hx, hy, hz;
  std::vector<double> n;        ///< estimates in the group
  std::vector<double> mean;     ///< mean of sqrt(max(p, 0)) over the group
  std::vector<double> scatter;  ///< sum of (sqrt(max(p, 0)) - mean)^2 over the group
  // What does not depend on the ellipse, computed once (set_profile_terms).
  std::vector<double> z;          ///< sqrt(q) of the mean: mean cos^2 theta_h
  std::vector<double> nz;         ///< n z
  std::vector<double> scatter_q;  ///< the scatter of sqrt(q): scatter cos^4 theta_h
  std::vector<double> q_sum;      ///< the group's sum of q: n z^2 + scatter_q
  // (nz, n) and (q_sum, n) of every group side by side: a bin's two sums are added as a pair
  // (math/double_pair.h: each lane rounds as the scalar sum).
  std::vector<double> nz_n, q_n;
  // Their sums over the groups in group order (what the criterion adds up every evaluation).
  double nz_total = 0.0, q_total = 0.0, n_total = 0.0;
  // Scratch of the criterion, kept between its ~60 evaluations per search (not state: each
  // overwrites it): fresh arrays of a UTIA table's ~29,000 groups cost their zeroing and page
  // faults every time.
  mutable std::vector<double> t;
  mutable std::vector<int> bin;
  // The groups' h turned to the axes at angle rotation_phi0 (the numerators of x and y in
  // profile_points), kept while the angle stays: most of a search's evaluations share it (the
  // ratio searches and the rescaling hold phi0), so only the angle's search turns h every time.
  mutable std::vector<double> turned_x, turned_y;
  mutable double rotation_phi0 = 0.0;
  mutable bool rotated = false;
};

/// Fills Estimates::z, nz, scatter_q and q_sum from h, n, mean and scatter.
void set_profile_terms(Estimates& e) {
  const std::size_t groups = e.hz.size();
  e.z.resize(groups);
  e.nz.resize(groups);
  e.scatter_q.resize(groups);
  e.q_sum.resize(groups);
  e.nz_n.resize(2 * groups);
  e.q_n.resize(2 * groups);
  for (std::size_t i = 0; i < groups; ++i) {
    const double factor = e.hz[i] * e.hz[i];
    e.z[i] = e.mean[i] * factor;
    e.nz[i] = e.n[i] * e.z[i];
    e.scatter_q[i] = e.scatter[i] * factor * factor;
    e.q_sum[i] = e.n[i] * e.z[i] * e.z[i] + e.scatter_q[i];
    e.nz_n[2 * i] = e.nz[i];
    e.nz_n[2 * i + 1] = e.n[i];
    e.q_n[2 * i] = e.q_sum[i];
    e.q_n[2 * i + 1] = e.n[i];
  }
  e.nz_total = e.q_total = e.n_total = 0.0;
  for (std::size_t i = 0; i < groups; ++i) {
    e.nz_total += e.nz[i];
    e.q_total += e.q_sum[i];
    e.n_total += e.n[i];
  }
}

/// t = log(1 + s) of every group for one ellipse, and the largest t (the first of equal ones, as
/// std::max_element finds it; kept in a register: the criterion runs ~60 times per search). Against
/// t the profile is sqrt(q), q = p cos^4 theta_h (the facet mass per unit slope area, a function
/// of s alone for an elliptical lobe): Estimates::z, which does not depend on the ellipse.
double profile_points(const Estimates& e, double phi0, double ax, double ay, std::vector<double>& t) {
  const std::size_t groups = e.hz.size();
  if (!e.rotated || std::memcmp(&e.rotation_phi0, &phi0, sizeof phi0) != 0) {
    const double c = std::cos(phi0), sn = std::sin(phi0);
    e.turned_x.resize(groups);
    e.turned_y.resize(groups);
    double* tx = e.turned_x.data();
    double* ty = e.turned_y.data();
    const double* hx = e.hx.data();
    const double* hy = e.hy.data();
    for (std::size_t i = 0; i < groups; ++i) {
      tx[i] = hx[i] * c + hy[i] * sn;
      ty[i] = -hx[i] * sn + hy[i] * c;
    }
    e.rotation_phi0 = phi0;
    e.rotated = true;
  }
  t.resize(groups);
  double* out = t.data();
  const double* tx = e.turned_x.data();
  const double* ty = e.turned_y.data();
  const double* hz = e.hz.data();
  // 1 + s of every group first (divisions without a call between them), then the logarithms.
  for (std::size_t i = 0; i < groups; ++i) {
    const double x = tx[i] / (hz[i] * ax);
    const double y = ty[i] / (hz[i] * ay);
    out[i] = 1.0 + x * x + y * y;
  }
  if (groups == 0) return 0.0;
  out[0] = std::log(out[0]);
  double t_max = out[0];
  for (std::size_t i = 1; i < groups; ++i) {
    const double v = std::log(out[i]);
    out[i] = v;
    if (t_max < v) t_max = v;
  }
  return t_max;
}

/// Fraction of the variance of sqrt(q) that a smooth function of t leaves unexplained: the
/// residual about the piecewise-linear interpolation of the bin means (a piecewise-constant
/// profile would add each bin's slope squared to the residual, which grows with the spread of t
/// and so biases the axis ratio low). A group of n estimates with mean m and scatter S about it
/// adds n (m - fit)^2 + S to the residual, exactly what its estimates add one by one.
double unexplained(const Estimates& e, double phi0, double ax, double ay) {
  std::vector<double>& t = e.t;
  const double t_max = profile_points(e, phi0, ax, ay, t);
  if (!(t_max > 0.0)) return 1.0;
  std::array<double, 2 * kProfileBins> sum_count{};  // per bin: the sum of nz, the sum of n
  std::vector<int>& bin = e.bin;
  bin.resize(t.size());
  // The bins first (divisions without the sums' chains through memory), then the sums.
  for (std::size_t i = 0; i < t.size(); ++i) {
    bin[i] = std::min(static_cast<int>(t[i] / t_max * kProfileBins), kProfileBins - 1);
  }
  {
    const int* bins = bin.data();
    const double* nz_n = e.nz_n.data();
    double* to = sum_count.data();
    for (std::size_t i = 0; i < t.size(); ++i) {
      double* slot = to + 2 * bins[i];
      store_pair(slot, load_pair(slot) + load_pair(nz_n + 2 * i));
    }
  }
  const double total = e.nz_total, n = e.n_total;
  const double total_variance = e.q_total - total * total / n;
  if (!(total_variance > 0.0)) return 1.0;
  // Bin means at the bin centres; empty bins are skipped by the interpolation. Entry k + 1 of
  // centre, mean and below is the k-th non-empty bin's: entry 0 and the one after the last hold
  // the ends' means with an infinite spacing, so the interpolation at either end gives w = 0 and
  // that end's mean exactly (m (1 - 0) + m 0 = m), as a branch to it would.
  std::array<double, kProfileBins + 2> centre{}, mean{}, below{};
  std::array<int, kProfileBins> position{};  // index in centre of each non-empty bin
  std::size_t centres = 0;
  for (int b = 0; b < kProfileBins; ++b) {
    const double sum = sum_count[2 * b], count = sum_count[2 * b + 1];
    if (count > 0.0) {
      position[b] = static_cast<int>(centres);
      centre[centres + 1] = (b + 0.5) * t_max / kProfileBins;
      mean[centres + 1] = sum / count;
      ++centres;
    }
  }
  if (centres == 0) return INFINITY;  // not reached: every group's bin is non-empty
  // The spacing below each centre (the same subtraction as per group, done once per centre).
  for (std::size_t k = 2; k <= centres; ++k) below[k] = centre[k] - centre[k - 1];
  below[1] = below[centres + 1] = INFINITY;
  mean[0] = mean[1];
  mean[centres + 1] = mean[centres];
  const double* ts = t.data();
  const int* bins = bin.data();
  const double* ns = e.n.data();
  const double* zs = e.z.data();
  const double* scatter = e.scatter_q.data();
  double residual = 0.0;
  for (std::size_t i = 0; i < t.size(); ++i) {
    // The first centre above t[i] (what upper_bound would find): the group's own bin is
    // non-empty, and every centre before it lies below t[i], every one after it above.
    const std::size_t own = static_cast<std::size_t>(position[static_cast<std::size_t>(bins[i])]) + 1;
    const std::size_t k = own + (centre[own] > ts[i] ? 0 : 1);
    const double w = (ts[i] - centre[k - 1]) / below[k];
    const double fit = mean[k - 1] * (1.0 - w) + mean[k] * w;
    residual += ns[i] * (zs[i] - fit) * (zs[i] - fit) + scatter[i];
  }
  return residual / total_variance;
}

/// The scale factor that moves the profile's half maximum to s = kHalfMaximumS.
double half_maximum_rescale(const Estimates& e, double phi0, double ax, double ay) {
  std::vector<double>& t = e.t;
  const double t_max = profile_points(e, phi0, ax, ay, t);
  if (!(t_max > 0.0)) return 1.0;
  std::array<double, 2 * kProfileBins> sum_count{};  // per bin: the sum of q, the sum of n
  for (std::size_t i = 0; i < t.size(); ++i) {
    const int b = std::min(static_cast<int>(t[i] / t_max * kProfileBins), kProfileBins - 1);
    // The group's sum of q (n m^2 + S, times cos^4 theta_h) and its estimates.
    double* slot = sum_count.data() + 2 * b;
    store_pair(slot, load_pair(slot) + load_pair(e.q_n.data() + 2 * i));
  }
  std::array<double, kProfileBins> sum{}, count{};
  for (int b = 0; b < kProfileBins; ++b) {
    sum[b] = sum_count[2 * b];
    count[b] = sum_count[2 * b + 1];
  }
  const double step = t_max / kProfileBins;
  int peak = -1;
  double peak_value = 0.0;
  for (int b = 0; b < kProfileBins; ++b) {
    if (count[b] > 0.0 && sum[b] / count[b] > peak_value) {
      peak_value = sum[b] / count[b];
      peak = b;
    }
  }
  if (peak < 0) return 1.0;
  double t_half = -1.0;
  double previous_t = (peak + 0.5) * step, previous_value = peak_value;
  for (int b = peak + 1; b < kProfileBins; ++b) {
    if (!(count[b] > 0.0)) continue;
    const double value = sum[b] / count[b];
    const double tb = (b + 0.5) * step;
    if (value < 0.5 * peak_value) {
      // Linear between the last bin above half and this one.
      const double w = (previous_value - 0.5 * peak_value) / std::max(previous_value - value, 1e-300);
      t_half = previous_t + w * (tb - previous_t);
      break;
    }
    previous_t = tb;
    previous_value = value;
  }
  // The profile never falls to half within the data: the lobe is broader than the scale (grow
  // it); a half maximum inside the first bin is unresolved (shrink it by the bin's extent).
  if (t_half < 0.0) return 2.0;
  t_half = std::max(t_half, 0.5 * step);
  const double s_half = std::expm1(t_half);
  return std::sqrt(s_half / kHalfMaximumS);
}

/// Golden-section minimum of f on [lo, hi] after `steps` reductions. A tie keeps the right-hand
/// probe, the rule the axis estimates were validated with (a tie means the criterion is flat
/// there, and either probe is as good).
double golden_minimum(const std::function<double(double)>& f, double lo, double hi, int steps) {
  GoldenSectionOptions options;
  options.max_iterations = steps;
  options.ties_keep_left = false;
  return minimize_golden_section(f, lo, hi, options).x;
}

/// The groups of the used half vectors, numbered in order of first appearance among them: from
/// the groups of all of them renumbered (the same groups group_equal_directions(used) finds).
DirectionGroups used_groups(const DirectionGroups& all, const std::vector<std::size_t>& used) {
  DirectionGroups out;
  out.group.resize(used.size());
  std::vector<int> renumbered(static_cast<std::size_t>(all.count), -1);
  for (std::size_t k = 0; k < used.size(); ++k) {
    int& g = renumbered[static_cast<std::size_t>(all.group[used[k]])];
    if (g < 0) g = out.count++;
    out.group[k] = g;
  }
  return out;
}


}  // namespace

LobeAxes circle_of(const LobeAxes& axes) {
  LobeAxes circle;
  circle.alpha_x = circle.alpha_y = circle.isotropic_alpha = axes.isotropic_alpha;
  circle.unexplained_isotropic = circle.unexplained_anisotropic = axes.unexplained_isotropic;
  return circle;
}

LobeAxes estimate_lobe_axes(const std::vector<Vec3>& h, const std::vector<double>& p,
                            double phi0_guess, bool anisotropic, const DirectionGroups* all_groups) {
  if (h.size() != p.size()) throw InvalidArgument("estimate_lobe_axes: h and p differ in length");
  if (all_groups && all_groups->group.size() != h.size()) all_groups = nullptr;
  std::vector<Vec3> used_h;
  std::vector<double> roots;
  std::vector<std::size_t> used;
  for (std::size_t i = 0; i < h.size(); ++i) {
    if (!(h[i].z >= kMinHalfVectorZ) || !std::isfinite(p[i])) continue;
    used_h.push_back(h[i]);
    roots.push_back(std::sqrt(std::max(p[i], 0.0)));
    used.push_back(i);
  }
  const DirectionGroups groups = all_groups ? used_groups(*all_groups, used) : group_equal_directions(used_h);
  Estimates e;
  e.hx.resize(groups.count);
  e.hy.resize(groups.count);
  e.hz.resize(groups.count);
  e.n.assign(groups.count, 0.0);
  e.mean.assign(groups.count, 0.0);
  e.scatter.assign(groups.count, 0.0);
  for (std::size_t i = 0; i < used_h.size(); ++i) {
    const int g = groups.group[i];
    e.hx[g] = used_h[i].x;
    e.hy[g] = used_h[i].y;
    e.hz[g] = used_h[i].z;
    e.n[g] += 1.0;
    e.mean[g] += roots[i];
  }
  for (int g = 0; g < groups.count; ++g) e.mean[g] /= e.n[g];
  for (std::size_t i = 0; i < used_h.size(); ++i) {
    const int g = groups.group[i];
    e.scatter[g] += (roots[i] - e.mean[g]) * (roots[i] - e.mean[g]);
  }
  set_profile_terms(e);
  LobeAxes axes;
  if (used_h.size() < 8) return axes;
  auto clamp_alpha = [](double a) { return std::clamp(a, kMinAlpha, kMaxAlpha); };
  // Isotropic: the scale alone (the criterion does not depend on it, the half maximum does).
  double alpha = 0.3;
  for (int round = 0; round < 8; ++round) {
    const double factor = half_maximum_rescale(e, 0.0, alpha, alpha);
    alpha = clamp_alpha(alpha * factor);
    if (std::fabs(std::log(factor)) < 0.02) break;
  }
  axes.alpha_x = axes.alpha_y = axes.isotropic_alpha = alpha;
  axes.unexplained_isotropic = unexplained(e, 0.0, alpha, alpha);
  axes.unexplained_anisotropic = axes.unexplained_isotropic;
  if (!anisotropic) return axes;

  // Anisotropic: alpha_x = alpha e^(r/2), alpha_y = alpha e^(-r/2); search r, then phi0, then r.
  double phi0 = phi0_guess;
  auto criterion = [&](double r, double angle) {
    return unexplained(e, angle, alpha * std::exp(0.5 * r), alpha * std::exp(-0.5 * r));
  };
  double ratio = golden_minimum([&](double r) { return criterion(r, phi0); }, -kMaxLogRatio,
                                kMaxLogRatio, 24);
  phi0 = golden_minimum([&](double a) { return criterion(ratio, a); }, phi0 - 0.25 * kPi,
                        phi0 + 0.25 * kPi, 18);
  ratio = golden_minimum([&](double r) { return criterion(r, phi0); }, ratio - 1.0, ratio + 1.0, 16);
  // Rescale with the shape fixed (the geometric mean scale alpha).
  for (int round = 0; round < 6; ++round) {
    const double factor =
        half_maximum_rescale(e, phi0, alpha * std::exp(0.5 * ratio), alpha * std::exp(-0.5 * ratio));
    alpha = clamp_alpha(alpha * factor);
    if (std::fabs(std::log(factor)) < 0.02) break;
  }
  const double aniso = criterion(ratio, phi0);
  if (aniso < axes.unexplained_isotropic) {
    axes.phi0 = wrap_angle(phi0, kPi);
    axes.alpha_x = clamp_alpha(alpha * std::exp(0.5 * ratio));
    axes.alpha_y = clamp_alpha(alpha * std::exp(-0.5 * ratio));
    axes.unexplained_anisotropic = aniso;
  }
  return axes;
}

}  // namespace brdfmap
