// Value-space fit of the closed-form elliptical profile (closed_form_fit.h).
#include "fit/closed_form_fit.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <vector>

#include "fit/closed_form_binning.h"
#include "fit/fresnel_fit.h"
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

// The sums over the bins that the channels' least squares are built from, at (beta, nu).
struct TrialSums {
  double g11 = 0.0, g12 = 0.0, g22 = 0.0, k = 0.0, kq = 0.0;
  std::array<double, 3> kv{}, kqv{};
};

// t of every bin first, then the sums: with no call between them the sums stay in registers
// (a call to exp or log1p would spill them every bin).
void fill_slopes(const ClosedFormBins& binned, double beta, double nu) {
  std::vector<double>& slopes = binned.slope_scratch;
  slopes.resize(binned.bins.size());
  for (std::size_t b = 0; b < binned.bins.size(); ++b) slopes[b] = student_t_slopes(binned.bins[b].s, beta, nu);
}

// The sums for a list of channels.
TrialSums trial_sums(const ClosedFormBins& binned, const std::vector<int>& channels, double beta, double nu) {
  fill_slopes(binned, beta, nu);
  const std::vector<double>& slopes = binned.slope_scratch;
  TrialSums sums;
  for (std::size_t b = 0; b < binned.bins.size(); ++b) {
    const ClosedFormBin& bin = binned.bins[b];
    const double t = slopes[b];
    const double t2 = t * t;
    sums.g11 += t2 * bin.wee;
    sums.g12 += t2 * bin.weeq;
    sums.g22 += t2 * bin.weeqq;
    sums.k += t * bin.we;
    sums.kq += t * bin.weq;
    for (int c : channels) {
      sums.kv[c] += t * bin.wev[c];
      sums.kqv[c] += t * bin.weqv[c];
    }
  }
  return sums;
}

// The sums for all three channels (this runs once per bin and trial, millions of times per
// fit): the eleven sums two at a time (closed_form_binning.h, sum_pair), each added in bin order
// as above, so the same numbers. Pair k of a bin is multiplied by (t^2, t), (t, t), (t, t^2),
// (t^2, t), (t, t) and weqv_2 by t.
TrialSums trial_sums_all(const ClosedFormBins& binned, double beta, double nu) {
  fill_slopes(binned, beta, nu);
  const std::vector<double>& slopes = binned.slope_scratch;
  DoublePair g11_k{0.0, 0.0}, kv01{0.0, 0.0}, kv2_g12{0.0, 0.0}, g22_kq{0.0, 0.0}, kqv01{0.0, 0.0};
  double kqv2 = 0.0;
  for (std::size_t b = 0; b < binned.bins.size(); ++b) {
    const ClosedFormBin& bin = binned.bins[b];
    const double t = slopes[b];
    const double t2 = t * t;
    const DoublePair tt{t, t}, t2_t{t2, t}, t_t2{t, t2};
    g11_k += sum_pair(bin, 0) * t2_t;
    kv01 += sum_pair(bin, 1) * tt;
    kv2_g12 += sum_pair(bin, 2) * t_t2;
    g22_kq += sum_pair(bin, 3) * t2_t;
    kqv01 += sum_pair(bin, 4) * tt;
    kqv2 += t * bin.weqv[2];
  }
  TrialSums sums;
  sums.g11 = g11_k[0];
  sums.k = g11_k[1];
  sums.kv = {kv01[0], kv01[1], kv2_g12[0]};
  sums.g12 = kv2_g12[1];
  sums.g22 = g22_kq[0];
  sums.kq = g22_kq[1];
  sums.kqv = {kqv01[0], kqv01[1], kqv2};
  return sums;
}

// The relative weighted squared error at (beta, nu), with (rho_d, a, b) solved per channel, on
// bins of one rise exponent's sums.
double error_of(const ClosedFormBins& binned, const ClosedFormSettings& settings, double beta, double nu,
                Rgb* rho_d) {
  static constexpr std::array<int, 3> kAllChannels = {0, 1, 2};
  const bool all = settings.channels.size() == 3 && std::equal(kAllChannels.begin(), kAllChannels.end(),
                                                               settings.channels.begin());
  const TrialSums sums = all ? trial_sums_all(binned, beta, nu) : trial_sums(binned, settings.channels, beta, nu);
  double error = 0.0, total = 0.0;
  for (int c : settings.channels) {
    const AmplitudeAccumulator acc =
        AmplitudeAccumulator::from_sums(sums.g11, sums.g12, sums.g22, sums.kv[c], sums.kqv[c], binned.wvv[c],
                                        binned.w, sums.k, sums.kq, binned.wv[c], binned.count);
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

// An error measured on one set of bins at the clamped logarithms (log_beta, log_nu), with the
// channels' rho_d when it was measured by fit_shape (rho_d_known).
struct Measured {
  double log_beta = 0.0, log_nu = 0.0, error = INFINITY;
  Rgb rho_d{};
  bool rho_d_known = false;
};

// The measurement at (log_beta, log_nu) exactly, or null.
const Measured* measured_at(const std::vector<Measured>& measured, double log_beta, double log_nu) {
  for (const Measured& m : measured) {
    if (m.log_beta == log_beta && m.log_nu == log_nu) return &m;
  }
  return nullptr;
}

// (beta, nu) for one kappa: a coarse grid (unless warm-started), then Nelder-Mead (first step
// `warm_step` in log beta when warm-started, stopping at `tolerance` in the logarithms).
// `start_error`, when given, receives the error at the start on these bins. `record`, when
// given, holds errors already measured on these bins (they are not computed again) and
// receives every error measured here.
ShapeFit fit_shape(const ClosedFormBins& binned, const ClosedFormSettings& settings, const ShapeFit* start,
                   double warm_step = 0.05, double tolerance = 1e-4, double* start_error = nullptr,
                   std::vector<Measured>* record = nullptr) {
  // Every error computed here, by its clamped logarithms: a point the search comes back to, or
  // one that clamps to a point already measured (the simplex beyond a bound), is not computed
  // again (the error is a function of the clamped point alone, so the numbers are the same).
  std::vector<Measured> own;
  std::vector<Measured>& measured = record ? *record : own;
  auto cost = [&](double lb, double ln) {
    const double clamped_lb = clamp_log_beta(lb), clamped_ln = clamp_log_nu(ln);
    if (const Measured* m = measured_at(measured, clamped_lb, clamped_ln)) return m->error;
    Measured m{clamped_lb, clamped_ln, INFINITY, {}, true};
    m.error = error_of(binned, settings, std::exp(clamped_lb), std::exp(clamped_ln), &m.rho_d);
    measured.push_back(m);
    return m.error;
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

ClosedFormFit fit_closed_form(const std::vector<ClosedFormSample>& samples, const ClosedFormSettings& settings,
                              const DirectionGroups* groups) {
  ClosedFormFit out;
  if (samples.empty()) return out;
  if (settings.rise_exponents.empty() || settings.rise_exponents.size() > kMaxRiseCandidates) return out;
  const ClosedFormGroups grouped(samples, settings.rise_exponents, groups);
  // The base axes turned by phi0 + angle.
  auto axes_at = [&](double angle) {
    return axes_rotation(settings.phi0 + angle, settings.alpha_x, settings.alpha_y);
  };
  // One candidate exponent's whole search; warm-started from the settings' shape only when
  // `warm_start` (the exponent the previous iteration chose: another one's shape may be far).
  auto solve = [&](int rise, bool warm_start) {
    ClosedFormFit fit;
    double angle = settings.start_angle;
    AxesRotation axes = axes_at(angle);
    auto bin = [&](const AxesRotation& at, double kappa_at, int bins = kBins) {
      return grouped.bin(rise, at, kappa_at, bins);
    };

    ShapeFit warm;
    const ShapeFit* start = nullptr;
    if (warm_start) {
      warm = {std::log(settings.start_beta), std::log(settings.start_nu), INFINITY};
      start = &warm;
    }
    double kappa = settings.start_kappa;
    ShapeFit shape = fit_shape(bin(axes, kappa), settings, start);
    if (settings.refine_ratio) {
      // Golden section over kappa, (beta, nu) warm-started from the neighbouring trial: each
      // probe starts from the fit at the probe kept beside it (the first two from the fit at
      // start_kappa).
      std::vector<ShapeFit> fits;  // by probe index
      auto trial = [&](const GoldenSectionProbe& p) {
        const ShapeFit from = p.beside < 0 ? shape : fits[p.beside];
        fits.push_back(fit_shape(bin(axes, p.x), settings, &from));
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
      std::vector<ClosedFormBins> probe_bins;  // by probe index: the refit's bins are the best probe's
      auto trial = [&](const GoldenSectionProbe& p) {
        probe_bins.push_back(bin(axes_at(p.x), kappa));
        return error_of(probe_bins.back(), settings, beta, nu, nullptr);
      };
      GoldenSectionOptions golden;
      golden.max_iterations = 1000;
      golden.x_tolerance = 1e-5;
      const GoldenSectionResult best = minimize_golden_section(
          trial, angle - settings.angle_bracket, angle + settings.angle_bracket, golden);
      if (best.value < shape.error) {
        const AxesRotation turned = axes_at(best.x);
        // The refit's first error is the probe's: the same bins at the same (beta, nu) when
        // the shape is within the clamps.
        std::vector<Measured> known;
        if (clamp_log_beta(shape.log_beta) == shape.log_beta && clamp_log_nu(shape.log_nu) == shape.log_nu) {
          known.push_back({shape.log_beta, shape.log_nu, best.value, {}, false});
        }
        const ShapeFit refitted =
            fit_shape(probe_bins[static_cast<std::size_t>(best.index)], settings, &shape, 0.05, 1e-4, nullptr, &known);
        if (refitted.error < shape.error) {
          shape = refitted;
          angle = best.x;
          axes = turned;
        }
      }
    }
    // The refinement on fine bins (see kFineBins).
    const ClosedFormBins fine = bin(axes, kappa, kFineBins);
    // The error at the unpolished shape on the fine bins is the polish's start error, measured
    // at the clamped logarithms: the same numbers when the shape is within the clamps.
    double unpolished_error = INFINITY;
    std::vector<Measured> fine_measured;
    const ShapeFit polished = fit_shape(fine, settings, &shape, 0.01, 1e-7, &unpolished_error, &fine_measured);
    if (clamp_log_beta(shape.log_beta) != shape.log_beta || clamp_log_nu(shape.log_nu) != shape.log_nu) {
      unpolished_error = error_of(fine, settings, std::exp(shape.log_beta), std::exp(shape.log_nu), nullptr);
    }
    if (polished.error <= unpolished_error) {
      shape = polished;
    }
    fit.beta = std::exp(shape.log_beta);
    fit.nu = std::exp(shape.log_nu);
    fit.kappa = kappa;
    fit.angle = angle;
    fit.rise_exponent = settings.rise_exponents[rise];
    // The error and rho_d at the kept shape: measured by the polish when the shape is within
    // the clamps (the same bins and the same (beta, nu)).
    const Measured* kept = measured_at(fine_measured, shape.log_beta, shape.log_nu);
    if (kept && kept->rho_d_known && clamp_log_beta(shape.log_beta) == shape.log_beta &&
        clamp_log_nu(shape.log_nu) == shape.log_nu) {
      fit.error = kept->error;
      fit.rho_d = kept->rho_d;
    } else {
      fit.error = error_of(fine, settings, fit.beta, fit.nu, &fit.rho_d);
    }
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
