// Value-space fit of the closed-form elliptical profile (closed_form_fit.h).
#include "fit/closed_form_fit.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <vector>

#include "fit/fresnel_fit.h"
#include "math/equal_directions.h"
#include "math/golden_section.h"
#include "math/nelder_mead.h"
#include "model/microfacet_density.h"
#include "model/model_parameters.h"

namespace brdfmap {

namespace {

// Bins of zeta(s) on [0, 1) inside which t(beta s) is taken constant: 1/512 of zeta is below
// 0.3 % of a GGX lobe's width at its steepest, enough to compare shapes and axis ratios. Taking
// t constant over a bin still biases (beta, nu) by ~1e-4 (a GGX plastic came out at nu =
// 1.0005, 2.7e-4 off at a held-out incidence), so the chosen shape is refined once more on
// bins 16 times finer (a warm-started Nelder-Mead; 3.8e-6 on the same cell).
constexpr int kBins = 512;
constexpr int kFineBins = 8192;

// The sums of one rise exponent's term q = (1 - k1.h)^n (ClosedFormSettings::rise_exponents).
struct RiseSums {
  double weeq = 0.0;   ///< sum w E^2 q
  double weeqq = 0.0;  ///< sum w E^2 q^2
  double weq = 0.0;    ///< sum w E q
  std::array<double, 3> weqv{};  ///< sum w E q v_c

  void add(const RiseSums& o) {
    weeq += o.weeq;
    weeqq += o.weeqq;
    weq += o.weq;
    for (int c = 0; c < 3; ++c) weqv[c] += o.weqv[c];
  }
};

// The sums the channel accumulators are built from, over the samples of one bin (t is applied
// per bin) or of one group of samples with the same half vector (which always share a bin).
struct Sums {
  double wee = 0.0;   ///< sum w E^2
  double we = 0.0;    ///< sum w E
  std::array<double, 3> wev{};   ///< sum w E v_c
  std::array<RiseSums, kMaxRiseCandidates> rise{};  ///< per candidate exponent
  std::size_t count = 0;

  /// Adds `o`; of the rise sums only the first `rises` (the candidates in use).
  void add(const Sums& o, int rises) {
    wee += o.wee;
    we += o.we;
    for (int c = 0; c < 3; ++c) wev[c] += o.wev[c];
    for (int r = 0; r < rises; ++r) rise[r].add(o.rise[r]);
    count += o.count;
  }
};

struct Bin : Sums {
  double s = 0.0;  ///< representative s (w E^2-weighted mean)
};

struct Binned {
  std::vector<Bin> bins;
  std::array<double, 3> wv{}, wvv{};
  double w = 0.0;
  std::size_t count = 0;
};

struct Slopes {
  double x2 = 0.0;  ///< (x / alpha_x)^2 on the base axes
  double y2 = 0.0;
};

/// h_x / h_z and h_y / h_z: a half vector's slopes before any rotation.
struct Tangent {
  double x = 0.0;
  double y = 0.0;
};

/// A Sums packed into consecutive doubles, of the rise sums only those in use: wee, we, wev,
/// then weeq, weeqq, weq, weqv per rise exponent. Binning streams every group's sums once per
/// trial, so they are kept as short as the candidates allow.
constexpr int kPackedBase = 5;
constexpr int kPackedPerRise = 6;
constexpr int packed_size(int rises) { return kPackedBase + kPackedPerRise * rises; }

void pack(const Sums& sum, int rises, double* out) {
  out[0] = sum.wee;
  out[1] = sum.we;
  for (int c = 0; c < 3; ++c) out[2 + c] = sum.wev[c];
  for (int r = 0; r < rises; ++r) {
    double* rise = out + kPackedBase + kPackedPerRise * r;
    rise[0] = sum.rise[r].weeq;
    rise[1] = sum.rise[r].weeqq;
    rise[2] = sum.rise[r].weq;
    for (int c = 0; c < 3; ++c) rise[3 + c] = sum.rise[r].weqv[c];
  }
}

void unpack(const double* in, int rises, Sums& sum) {
  sum.wee = in[0];
  sum.we = in[1];
  for (int c = 0; c < 3; ++c) sum.wev[c] = in[2 + c];
  for (int r = 0; r < rises; ++r) {
    const double* rise = in + kPackedBase + kPackedPerRise * r;
    sum.rise[r].weeq = rise[0];
    sum.rise[r].weeqq = rise[1];
    sum.rise[r].weq = rise[2];
    for (int c = 0; c < 3; ++c) sum.rise[r].weqv[c] = rise[3 + c];
  }
}

/// The samples grouped by half vector (math/equal_directions.h): each trial bins the groups,
/// not the samples. `totals` holds the sums over all samples that do not depend on the bins.
struct Grouped {
  int rises = 0;                  ///< rise exponents summed (ClosedFormSettings::rise_exponents)
  std::vector<Tangent> tangents;  ///< per group
  std::vector<double> packed;     ///< per group, packed_size(rises) doubles (pack)
  std::vector<std::size_t> counts;  ///< samples per group
  Binned totals;                  ///< wv, wvv, w, count; no bins
};

Grouped group_samples(const std::vector<ClosedFormSample>& samples, const std::vector<double>& exponents) {
  std::vector<Vec3> half_vectors;
  half_vectors.reserve(samples.size());
  for (const ClosedFormSample& p : samples) half_vectors.push_back(p.h);
  const DirectionGroups groups = group_equal_directions(half_vectors);
  Grouped out;
  out.rises = static_cast<int>(exponents.size());
  out.tangents.resize(groups.count);
  std::vector<Sums> sums(groups.count);
  for (std::size_t i = 0; i < samples.size(); ++i) {
    const ClosedFormSample& p = samples[i];
    const int g = groups.group[i];
    out.tangents[g] = {p.h.x / p.h.z, p.h.y / p.h.z};
    Sums& sum = sums[g];
    const double w = p.weight, e = p.lobe_scale;
    const double wee = w * e * e;
    sum.wee += wee;
    sum.we += w * e;
    for (int c = 0; c < 3; ++c) {
      sum.wev[c] += w * e * p.value[c];
      out.totals.wv[c] += w * p.value[c];
      out.totals.wvv[c] += w * p.value[c] * p.value[c];
    }
    for (std::size_t r = 0; r < exponents.size(); ++r) {
      const double q = rise_term(p.cos_d, exponents[r]);
      RiseSums& rise = sum.rise[r];
      rise.weeq += wee * q;
      rise.weeqq += wee * q * q;
      rise.weq += w * e * q;
      for (int c = 0; c < 3; ++c) rise.weqv[c] += w * e * q * p.value[c];
    }
    ++sum.count;
    out.totals.w += w;
    ++out.totals.count;
  }
  const int size = packed_size(out.rises);
  out.packed.resize(sums.size() * size);
  out.counts.resize(sums.size());
  for (std::size_t g = 0; g < sums.size(); ++g) {
    pack(sums[g], out.rises, &out.packed[g * size]);
    out.counts[g] = sums[g].count;
  }
  return out;
}

// Each group's packed sums added to its bin's, in group order (as Sums::add would, field by
// field); a bin's slot holds sum w E^2 s, then the packed sums. `Size` is packed_size(rises).
static_assert(kMaxRiseCandidates == 2, "bin_samples dispatches on 1 or 2 rise exponents");

template <int Size>
void accumulate_bins(const Grouped& grouped, const std::vector<Slopes>& slopes, double ex, double ey, int bins,
                     std::vector<double>& slots, std::vector<std::size_t>& counts) {
  constexpr int kSlot = Size + 1;
  for (std::size_t i = 0; i < grouped.counts.size(); ++i) {
    const double s = slopes[i].x2 * ex + slopes[i].y2 * ey;
    const double zeta = elliptical_coordinate(s);
    const int b = std::min(bins - 1, static_cast<int>(zeta * bins));
    double* slot = &slots[static_cast<std::size_t>(b) * kSlot];
    const double* sums = &grouped.packed[i * Size];
    slot[0] += sums[0] * s;
    for (int k = 0; k < Size; ++k) slot[1 + k] += sums[k];
    counts[b] += grouped.counts[i];
  }
}

Binned bin_samples(const Grouped& grouped, const std::vector<Slopes>& slopes, double kappa, int bins = kBins) {
  Binned out = grouped.totals;
  const double ex = std::exp(-kappa), ey = std::exp(kappa);
  const int size = packed_size(grouped.rises);
  std::vector<double> slots(static_cast<std::size_t>(bins) * (size + 1), 0.0);
  std::vector<std::size_t> counts(bins, 0);
  switch (grouped.rises) {
    case 1: accumulate_bins<packed_size(1)>(grouped, slopes, ex, ey, bins, slots, counts); break;
    case 2: accumulate_bins<packed_size(2)>(grouped, slopes, ex, ey, bins, slots, counts); break;
    default: break;  // fit_closed_form admits 1 to kMaxRiseCandidates exponents (static_assert below)
  }
  // Only occupied bins count (error_of skips the others): only they are kept.
  for (int b = 0; b < bins; ++b) {
    if (counts[b] == 0) continue;
    const double* slot = &slots[static_cast<std::size_t>(b) * (size + 1)];
    Bin bin;
    unpack(slot + 1, grouped.rises, bin);
    bin.count = counts[b];
    bin.s = slot[0];
    if (bin.wee > 0.0) bin.s /= bin.wee;
    out.bins.push_back(bin);
  }
  return out;
}

// The relative weighted squared error at (beta, nu), with (rho_d, a, b) solved per channel, for
// the rise exponent settings.rise_exponents[rise].
double error_of(const Binned& binned, const ClosedFormSettings& settings, int rise, double beta, double nu,
                Rgb* rho_d) {
  std::array<double, 3> kv{}, kqv{};
  double g11 = 0.0, g12 = 0.0, g22 = 0.0, k = 0.0, kq = 0.0;
  for (const Bin& bin : binned.bins) {
    if (bin.count == 0) continue;
    const double t = student_t_slopes(bin.s, beta, nu);
    const double t2 = t * t;
    const RiseSums& q = bin.rise[rise];
    g11 += t2 * bin.wee;
    g12 += t2 * q.weeq;
    g22 += t2 * q.weeqq;
    k += t * bin.we;
    kq += t * q.weq;
    for (int c : settings.channels) {
      kv[c] += t * bin.wev[c];
      kqv[c] += t * q.weqv[c];
    }
  }
  double error = 0.0, total = 0.0;
  for (int c : settings.channels) {
    const AmplitudeAccumulator acc = AmplitudeAccumulator::from_sums(
        g11, g12, g22, kv[c], kqv[c], binned.wvv[c], binned.w, k, kq, binned.wv[c], binned.count);
    const AmplitudeDiffuseFit fit = fit_amplitude_and_diffuse(acc, settings.bounded, settings.rho_d_max[c]);
    error += fit.amplitude.error;
    total += binned.wvv[c];
    if (rho_d) (*rho_d)[c] = fit.rho_d;
  }
  return total > 0.0 ? error / total : INFINITY;
}

double clamp_log_beta(double x) { return std::clamp(x, std::log(1e-3), std::log(1e3)); }
// nu > 1/2: below it the mean slope is infinite, and with it the projected area g of every
// direction off the normal (model/shadowing_table.h); 0.6 keeps g's table well conditioned.
constexpr double kMinNu = 0.6, kMaxNu = 1000.0;
double clamp_log_nu(double x) { return std::clamp(x, std::log(kMinNu), std::log(kMaxNu)); }

struct ShapeFit {
  double log_beta = 0.0, log_nu = 0.0, error = INFINITY;
};

// (beta, nu) for one kappa: a coarse grid (unless warm-started), then Nelder-Mead (first step
// `warm_step` in log beta when warm-started, stopping at `tolerance` in the logarithms).
// `start_error`, when given, receives the error at the start on these bins.
ShapeFit fit_shape(const Binned& binned, const ClosedFormSettings& settings, int rise, const ShapeFit* start,
                   double warm_step = 0.05, double tolerance = 1e-4, double* start_error = nullptr) {
  auto cost = [&](double lb, double ln) {
    return error_of(binned, settings, rise, std::exp(clamp_log_beta(lb)), std::exp(clamp_log_nu(ln)), nullptr);
  };
  ShapeFit best;
  if (start) {
    // The start's error was measured on other bins (another kappa): measure it here.
    best = {start->log_beta, start->log_nu, cost(start->log_beta, start->log_nu)};
  } else {
    for (int i = 0; i < 13; ++i) {
      const double lb = std::log(0.05) + (std::log(20.0) - std::log(0.05)) * i / 12.0;
      for (int j = 0; j < 9; ++j) {
        const double ln = std::log(kMinNu) + (std::log(kMaxNu) - std::log(kMinNu)) * j / 8.0;
        const double e = cost(lb, ln);
        if (e < best.error) best = {lb, ln, e};
      }
    }
  }
  if (start && start_error) *start_error = best.error;
  const double step = start ? warm_step : 0.25;
  // The simplex's first vertex is the point just measured: its error is not computed again.
  const ShapeFit first = best;
  const NelderMeadResult r = minimize_nelder_mead(
      [&](const std::vector<double>& x) {
        if (x[0] == first.log_beta && x[1] == first.log_nu) return first.error;
        return cost(x[0], x[1]);
      },
      {best.log_beta, best.log_nu}, {step, 1.5 * step}, tolerance, 200);
  if (r.value < best.error) best = {clamp_log_beta(r.x[0]), clamp_log_nu(r.x[1]), r.value};
  return best;
}

}  // namespace

ClosedFormFit fit_closed_form(const std::vector<ClosedFormSample>& samples, const ClosedFormSettings& settings) {
  ClosedFormFit out;
  if (samples.empty()) return out;
  if (settings.rise_exponents.empty() || settings.rise_exponents.size() > kMaxRiseCandidates) return out;
  const Grouped grouped = group_samples(samples, settings.rise_exponents);
  // The squared slopes on the base axes turned by phi0 + angle, from the slopes h_xy / h_z
  // computed once per group (the angle search turns them many times).
  auto slopes_at = [&](double angle) {
    std::vector<Slopes> out_slopes;
    out_slopes.reserve(grouped.tangents.size());
    const double c = std::cos(settings.phi0 + angle) / settings.alpha_x;
    const double sx = std::sin(settings.phi0 + angle) / settings.alpha_x;
    const double cy = std::cos(settings.phi0 + angle) / settings.alpha_y;
    const double sy = std::sin(settings.phi0 + angle) / settings.alpha_y;
    for (const Tangent& t : grouped.tangents) {
      const double x = t.x * c + t.y * sx;
      const double y = -t.x * sy + t.y * cy;
      out_slopes.push_back({x * x, y * y});
    }
    return out_slopes;
  };
  // One candidate exponent's whole search; warm-started from the settings' shape only when
  // `warm_start` (the exponent the previous iteration chose: another one's shape may be far).
  auto solve = [&](int rise, bool warm_start) {
    ClosedFormFit fit;
    double angle = settings.start_angle;
    std::vector<Slopes> slopes = slopes_at(angle);

    ShapeFit warm;
    const ShapeFit* start = nullptr;
    if (warm_start) {
      warm = {std::log(settings.start_beta), std::log(settings.start_nu), INFINITY};
      start = &warm;
    }
    double kappa = settings.start_kappa;
    ShapeFit shape = fit_shape(bin_samples(grouped, slopes, kappa), settings, rise, start);
    if (settings.refine_ratio) {
      // Golden section over kappa, (beta, nu) warm-started from the neighbouring trial: each
      // probe starts from the fit at the probe kept beside it (the first two from the fit at
      // start_kappa).
      std::vector<ShapeFit> fits;  // by probe index
      auto trial = [&](const GoldenSectionProbe& p) {
        const ShapeFit from = p.beside < 0 ? shape : fits[p.beside];
        fits.push_back(fit_shape(bin_samples(grouped, slopes, p.x), settings, rise, &from));
        return fits.back().error;
      };
      GoldenSectionOptions golden;
      // The tolerance ends the search: the bracket is at most 2 kMaxAxisRatioChange wide.
      golden.max_iterations = 1000;
      golden.x_tolerance = 4e-3;
      const GoldenSectionResult best = minimize_golden_section(
          trial, std::max(-kMaxAxisRatioChange, settings.start_kappa - settings.ratio_bracket),
          std::min(kMaxAxisRatioChange, settings.start_kappa + settings.ratio_bracket), golden);
      const ShapeFit& better = fits[best.index];
      if (better.error < shape.error) {
        shape = better;
        kappa = best.x;
      }
    }
    if (settings.refine_angle) {
      // The axes' angle, by golden section with the shape held (one error per probe, not a
      // Nelder-Mead: the angle and the shape barely interact, and the outer iterations
      // alternate them anyway); the shape is refitted at the angle found. The axis estimate's
      // angle is ~3e-4 rad off for a 7:1 lobe, which moves s by ~0.8 % at the lobe's flank.
      const double beta = std::exp(shape.log_beta), nu = std::exp(shape.log_nu);
      auto trial = [&](const GoldenSectionProbe& p) {
        return error_of(bin_samples(grouped, slopes_at(p.x), kappa), settings, rise, beta, nu, nullptr);
      };
      GoldenSectionOptions golden;
      golden.max_iterations = 1000;
      golden.x_tolerance = 1e-5;
      const GoldenSectionResult best = minimize_golden_section(
          trial, angle - settings.angle_bracket, angle + settings.angle_bracket, golden);
      if (best.value < shape.error) {
        const std::vector<Slopes> turned = slopes_at(best.x);
        const ShapeFit refitted = fit_shape(bin_samples(grouped, turned, kappa), settings, rise, &shape);
        if (refitted.error < shape.error) {
          shape = refitted;
          angle = best.x;
          slopes = turned;
        }
      }
    }
    // The refinement on fine bins (see kFineBins).
    const Binned fine = bin_samples(grouped, slopes, kappa, kFineBins);
    // The error at the unpolished shape on the fine bins is the polish's start error, measured
    // at the clamped logarithms: the same numbers when the shape is within the clamps.
    double unpolished_error = INFINITY;
    const ShapeFit polished = fit_shape(fine, settings, rise, &shape, 0.01, 1e-7, &unpolished_error);
    if (clamp_log_beta(shape.log_beta) != shape.log_beta || clamp_log_nu(shape.log_nu) != shape.log_nu) {
      unpolished_error = error_of(fine, settings, rise, std::exp(shape.log_beta), std::exp(shape.log_nu), nullptr);
    }
    if (polished.error <= unpolished_error) {
      shape = polished;
    }
    fit.beta = std::exp(shape.log_beta);
    fit.nu = std::exp(shape.log_nu);
    fit.kappa = kappa;
    fit.angle = angle;
    fit.rise_exponent = settings.rise_exponents[rise];
    fit.error = error_of(fine, settings, rise, fit.beta, fit.nu, &fit.rho_d);
    fit.valid = std::isfinite(fit.error);
    return fit;
  };
  // The first candidate is the preferred one; another is taken only when its error is below
  // (1 - kLinearRiseTolerance) times the first's.
  for (std::size_t r = 0; r < settings.rise_exponents.size(); ++r) {
    const bool warm_start = settings.start_valid && settings.rise_exponents[r] == settings.start_rise_exponent;
    const ClosedFormFit fit = solve(static_cast<int>(r), warm_start);
    if (r == 0 || (fit.valid && (!out.valid || fit.error < (1.0 - kLinearRiseTolerance) * out.error))) out = fit;
  }
  return out;
}

}  // namespace brdfmap
