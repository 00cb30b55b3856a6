// fit_brdf: the outer loop of the MAP-EM reconstruction (docs/method.md section 2):
//   1. rho_d from the robust separation (diffuse_separation.h);
//   2. bin the specular residual, converted to a density estimate with the current <h.n>, g
//      and F, onto the grid of d (observed_distribution.h);
//   3. re-fit the density to d by MAP-EM (em_fitter.h), warm-started from the previous fit;
//   4. recompute <h.n> and g (shadowing_table.h) and fit the specular amplitude per channel
//      (fresnel_fit.h: free a + b (1 - c)^n, bounded, or the paper's Schlick R_s grid); repeat
//      2-4 until the model's predictions at the samples change by less than `tolerance`
//      (relative RMS), or the outer iteration cap.
// The elliptical form (the default) first finds the lobe's axes (lobe_axes.h) from the density
// estimates of the first binning, and decides isotropy; its d is one-dimensional (over zeta).
//   5. elliptical, profile auto or student-t: the closed-form profile, fitted to the samples
//      themselves with rho_d and the amplitude (closed_form_fit.h). Under auto the mixture is
//      tried only when the closed form misses the observed samples by more than
//      kClosedFormAdequate, replaces it only when its observed error is clearly lower
//      (kProfileTolerance), and then finishes its budget.
//   6. closed form, tail index auto or ggx: the lobe refined as GGX (nu = 1) on the samples with
//      rho_d and the amplitude (ggx_refinement.h), kept under auto unless the free nu fits
//      clearly better (kGgxTolerance).
#include "fit/fitter.h"

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <optional>
#include <sstream>
#include <vector>

#include "fit/diffuse_separation.h"
#include "fit/em_fitter.h"
#include "fit/fresnel_fit.h"
#include "fit/lobe_axes.h"
#include "fit/observed_distribution.h"
#include "fit/closed_form_fit.h"
#include "fit/ggx_refinement.h"
#include "fit/log_ratio_stage.h"
#include "fit/noise_model.h"
#include "fit/prepared_sample.h"
#include "math/errors.h"
#include "model/microfacet_density.h"
#include "model/fitted_brdf.h"
#include "model/shadowing_table.h"

namespace brdfmap {

namespace {

using Clock = std::chrono::steady_clock;

// FitProgress::objective of a stage without one.
constexpr double kNoObjective = std::numeric_limits<double>::quiet_NaN();
// Interior gaps up to 2 x 4 cells wide are closed before every EM (fill_interior_gaps).
constexpr int kGapRadius = 4;
// Isotropy `auto`: the anisotropic ellipse is kept when it leaves at most this fraction of the
// variance the best circle leaves unexplained (and the axes differ by more than 10%).
constexpr double kAnisotropyGain = 0.9;
constexpr double kIsotropicRatio = 1.1;
// F may exceed 1 by this much before the fit reports the physical bound exceeded: a Schlick
// lobe (F(grazing) = 1 exactly) refitted from noisy samples lands a percent or two either side.
constexpr double kAmplitudeBoundTolerance = 0.05;
// Profile `auto`: the mixture replaces the closed form only when its observed relative RMS is
// lower by more than this fraction (two shape numbers extrapolate past the data by their family,
// a mixture by its last components).
constexpr double kProfileTolerance = 0.10;
// The closed form's amplitude: the rise is tied across channels unless the free rises lower the
// weighted squared error by more than this fraction (two numbers more).
constexpr double kSharedRiseTolerance = 0.02;
// After its first search the axes' ratio (log) is refined within this distance of its last value.
constexpr double kRatioRefinementStep = 0.04;
// Later refinements of the axes' angle search within this many radians of the last value.
constexpr double kAngleRefinementStep = 0.003;
// An angle refinement that moved the axes by less than this (radians) ends their refinement.
constexpr double kAngleSettled = 2e-5;
// Profile `auto`: the mixture is tried only when the closed form's observed relative RMS (cos^2
// weighted, fit_quality.h) exceeds this: the suite's bound on the observed error. Below it the
// mixture was never kept on the suite or the goniometer-like tables, and trying it costs about
// 40 % of a fit; a noisy measurement above it tries the mixture as before.
constexpr double kClosedFormAdequate = 0.05;
// Profile `auto`: outer iterations of the mixture before it is compared with the closed form.
constexpr int kAutoMixtureIterations = 2;
// Tail index `auto`: the closed form's lobe becomes GGX (nu = 1, ggx_refinement.h) unless its
// weighted squared error is more than this fraction above the free tail's: GGX is one number
// fewer and the family renderers take, so it is kept whenever the samples do not tell the two
// apart.
constexpr double kGgxTolerance = 0.02;
// ... and is not refined on all samples when its error on the refinement's subset is more than
// this fraction above the free tail's error (the noisy Ward satin: 22x on the subset, 7x on all
// samples): the decision is clear there.
constexpr double kGgxScreen = 0.5;
// A weighted squared error over the weighted sum of values^2 below this is rounding: a relative
// RMS of 4 machine epsilons (an exact GGX through the model's formula is 2e-16 to 4e-16 off
// the same GGX written as D G1 G1 F / (4 cos cos)).
constexpr double kRoundingError = 16.0 * 4.93e-32;

double seconds_since(Clock::time_point start) {
  return std::chrono::duration<double>(Clock::now() - start).count();
}

/// The current density of each lobe with its normalisers; empty before the first EM.
struct LobeModel {
  std::optional<MicrofacetDensity> density;
  std::optional<ShadowingTable> shadowing;

  /// 4 g(k1) g(k2) / <h.n>: the factor turning a specular value / F into p(h). Before the
  /// first fit, the sharp-lobe limit g(k) = (k.n) <h.n> with <h.n> = 1.
  double inverse_factor(const PreparedSample& s) const {
    if (!shadowing || !(shadowing->mean_cosine() > 0.0)) return 4.0 * s.k1.z * s.k2.z;
    // The closed form takes the directions (no sine or cosine), the table the angles (no
    // arc tangent).
    if (shadowing->closed_form()) {
      return 4.0 * shadowing->g(s.k1) * shadowing->g(s.k2) / shadowing->mean_cosine();
    }
    return 4.0 * shadowing->g_at(s.theta_i, s.phi_i) * shadowing->g_at(s.theta_o, s.phi_o) /
           shadowing->mean_cosine();
  }
  /// K = p <h.n> / (4 g g), the specular value divided by F.
  double lobe_factor(const PreparedSample& s) const {
    if (!density || !shadowing || !(shadowing->mean_cosine() > 0.0)) return 0.0;
    const double value = density->evaluate_fast(s.h) / inverse_factor(s);
    return std::isfinite(value) ? value : 0.0;
  }
};

double initial_r_s(FresnelRange range) { return range == FresnelRange::metal ? 0.7 : 0.05; }

DensityParameters to_density(const EmState& state, const DistributionGrid& grid) {
  DensityParameters p;
  p.form = grid.form;
  p.rho_s = state.rho_s;
  p.u = {state.u.weights, state.u.offset, state.u.spacing, state.u.period};
  p.v = {state.v.weights, state.v.offset, state.v.spacing, state.v.period};
  p.phi0 = grid.form == DensityForm::separable ? 0.0 : grid.phi0;
  if (grid.form == DensityForm::elliptical) {
    p.alpha_x = grid.alpha_x;
    p.alpha_y = grid.alpha_y;
  }
  return p;
}

/// True when every observed sample has the same phi_i (a goniometer's single incidence plane):
/// such a table cannot tell an anisotropic lobe from an isotropic one.
bool single_incidence_azimuth(const std::vector<double>& phi_i) {
  for (double phi : phi_i) {
    if (std::fabs(std::remainder(phi - phi_i.front(), kTwoPi)) > 1e-6) return false;
  }
  return true;
}

/// Elliptical grid for the axes: 2 cells of zeta in [0, 1] per theta bin of the preset.
DistributionGrid elliptical_grid(const LobeAxes& axes, int theta_bins) {
  return make_elliptical_grid(2 * theta_bins, axes.phi0, axes.alpha_x, axes.alpha_y);
}

/// Principal axis of the core of d in unrotated slope space (cells above 5% of the peak).
double principal_axis(const ObservedDistribution& d) {
  const double peak = d.value.maxCoeff();
  double sxx = 0.0, syy = 0.0, sxy = 0.0;
  const Eigen::MatrixXd mass = d.mass();
  for (int i = 0; i < d.grid.a_count(); ++i) {
    for (int j = 0; j < d.grid.b_count(); ++j) {
      if (!(d.value(i, j) >= 0.05 * peak) || !(peak > 0.0)) continue;
      const double x = d.grid.a_nodes[i];
      const double y = d.grid.b_nodes[j];
      sxx += mass(i, j) * x * x;
      syy += mass(i, j) * y * y;
      sxy += mass(i, j) * x * y;
    }
  }
  if (sxx + syy <= 0.0) return 0.0;
  return 0.5 * std::atan2(2.0 * sxy, sxx - syy);
}

/// True when the cells at or above half the peak of d span at most 2 cells along an axis
/// through the peak: the lobe is not resolved by the grid.
bool peak_is_unresolved(const ObservedDistribution& d) {
  Eigen::Index pi = 0, pj = 0;
  const double peak = d.value.maxCoeff(&pi, &pj);
  if (!(peak > 0.0)) return false;
  int along_a = 0, along_b = 0;
  for (Eigen::Index i = 0; i < d.value.rows(); ++i) along_a += d.value(i, pj) >= 0.5 * peak ? 1 : 0;
  for (Eigen::Index j = 0; j < d.value.cols(); ++j) along_b += d.value(pi, j) >= 0.5 * peak ? 1 : 0;
  return along_a <= 2 || along_b <= 2;
}

std::string format_r_s_note(int channel, double r_s, FresnelRange range) {
  static const char* names[] = {"r", "g", "b"};
  std::ostringstream out;
  out << "R_s of channel " << names[channel] << " = " << r_s << " lies outside the "
      << (range == FresnelRange::metal ? "metal (0.5-0.9)"
                                       : range == FresnelRange::dielectric ? "dielectric (0.02-0.2)"
                                                                           : "metal and dielectric")
      << " range";
  if (r_s > 1.0) out << " (above 1: the data is brighter than a perfect mirror; a scaled table?)";
  return out.str();
}

/// The share of F at normal incidence that F must lose towards grazing (b_c < -share a_c) before
/// auto tries the linear rise: a Ward-like lobe fitted with n = 5 sits at b = -a; a metal's red
/// channel (a near 1, b near 0) can dip a little below 0 in an early iteration, and a search
/// more for it costs ~15 % of the fit (brushed copper, paired runs: 0.215 -> 0.257 s) and keeps n = 5.
constexpr double kDimmingShare = 0.25;

/// The rise exponent's part of FitDiagnostics::amplitude_reason.
std::string rise_exponent_reason(const FitOptions& opt, double exponent, bool closed_form, bool linear_tried) {
  std::ostringstream out;
  out << "; rise (1 - k.h)^" << exponent;
  if (opt.rise_exponent != RiseExponent::automatic) {
    out << " (requested)";
  } else if (!closed_form) {
    out << " (Schlick's; only the closed-form profile tries the linear rise)";
  } else if (opt.per_channel_lobe) {
    out << " (Schlick's; one exponent per model, so a lobe per channel keeps it)";
  } else if (!linear_tried) {
    out << " (Schlick's; the linear rise was not tried: the amplitude never dimmed towards grazing)";
  } else if (exponent == kLinearRiseExponent) {
    out << " (linear: it fitted the samples more than " << 100.0 * kLinearRiseTolerance
        << " % better than Schlick's fifth power)";
  } else {
    out << " (Schlick's: the linear rise did not fit the samples more than " << 100.0 * kLinearRiseTolerance
        << " % better)";
  }
  return out.str();
}

/// Sets amplitude_exceeds_bound (with its note) when some channel's F can exceed 1.
void check_amplitude_bound(const FitParameters& params, FitDiagnostics& diag) {
  if (diag.amplitude_exceeds_bound) return;
  for (int c = 0; c < 3; ++c) {
    // F reaches its maximum a + b at grazing (b >= 0) or a at normal incidence (b < 0).
    const double peak = params.fresnel_r0[c] + std::max(params.fresnel_rise[c], 0.0);
    if (peak > 1.0 + kAmplitudeBoundTolerance) diag.amplitude_exceeds_bound = true;
  }
  if (diag.amplitude_exceeds_bound) {
    diag.notes.push_back("the specular amplitude exceeds the physical bound (F above 1.05 for some "
                         "channel): the lobe reflects more than a perfect mirror's facets would; "
                         "use --amplitude bounded for an energy-conserving fit");
  }
}

/// Largest magnitude of the finite observed values the fit squares without trouble. Why: the
/// fit squares values (weights, moments, the objective); past about 1e154 the squares overflow
/// (a table of 1e154s "succeeded" with rho_d = 0) and below about 1e-154 they underflow.
constexpr double kLargestUnscaled = 1e50;
constexpr double kSmallestUnscaled = 1e-50;

FitResult fit_in_range(const BrdfTable& table, const FitOptions& options,
                       const ProgressCallback& progress);

}  // namespace

FitResult fit_brdf(const BrdfTable& table, const FitOptions& options,
                   const ProgressCallback& progress) {
  double largest = 0.0;
  for (const BrdfSample& s : table.samples) {
    if (s.missing) continue;
    for (int c = 0; c < 3; ++c) {
      if (std::isfinite(s.value[c])) largest = std::max(largest, std::abs(s.value[c]));
    }
  }
  if (!(largest > kLargestUnscaled) && !(largest > 0.0 && largest < kSmallestUnscaled)) {
    return fit_in_range(table, options, progress);
  }
  // The model is linear in the values (rho_d / pi + F p, p a density): fit the table scaled to
  // a largest value of 1, then scale rho_d and the amplitude F back.
  BrdfTable scaled = table;
  for (BrdfSample& s : scaled.samples) {
    if (s.missing) continue;
    for (int c = 0; c < 3; ++c) s.value[c] /= largest;
  }
  FitResult result = fit_in_range(scaled, options, progress);
  FitDiagnostics& diag = result.diagnostics;
  std::ostringstream note;
  note << "the values were divided by their largest magnitude " << largest
       << " for the fit (squares of such values leave the double range); rho_d and the "
          "amplitude are scaled back, the objective trace is that of the scaled table";
  diag.notes.push_back(note.str());
  if (diag.status == FitStatus::failed) return result;
  FitParameters& params = result.parameters;
  for (int c = 0; c < 3; ++c) {
    params.rho_d[c] *= largest;
    params.fresnel_r0[c] *= largest;
    params.fresnel_rise[c] *= largest;
    if (!std::isfinite(params.rho_d[c]) || !std::isfinite(params.fresnel_r0[c]) ||
        !std::isfinite(params.fresnel_rise[c])) {
      diag.status = FitStatus::failed;
      diag.reason = "the fitted diffuse albedo or amplitude scaled back to the table's values "
                    "leaves the double range (largest value " + std::to_string(largest) + ")";
      return result;
    }
  }
  // A bounded amplitude is bounded for the scaled table: the flag is about the physics.
  if (result.options.amplitude != AmplitudeMode::bounded) check_amplitude_bound(params, diag);
  return result;
}

namespace {

FitResult fit_in_range(const BrdfTable& table, const FitOptions& options,
                       const ProgressCallback& progress) {
  const Clock::time_point start = Clock::now();
  FitResult result;
  const FitOptions opt = resolve_quality_preset(options);  // throws InvalidArgument
  result.options = opt;
  FitDiagnostics& diag = result.diagnostics;
  diag.observed_samples = table.observed_count();
  diag.missing_samples = table.missing_count();
  // The part of the whole fit the current pass of the outer loop covers: under profile auto the
  // mixture, the closed form and (when it is kept) the rest of the mixture run one after the
  // other, and the fraction reported must not go back.
  double pass_start = 0.0, pass_span = 1.0;
  auto report = [&](const char* stage, int outer, int inner, double objective, double fraction) {
    if (!progress) return;
    FitProgress p{stage, outer, inner, objective, pass_start + pass_span * std::clamp(fraction, 0.0, 1.0)};
    if (!progress(p)) throw Cancelled("fit cancelled by the progress callback");
  };
  auto fail = [&](const std::string& reason) {
    diag.status = FitStatus::failed;
    diag.reason = reason;
    diag.timings_seconds["total"] = seconds_since(start);
    return result;
  };

  // Observed samples above the horizon, with their fixed geometry.
  std::vector<PreparedSample> samples;
  samples.reserve(table.samples.size());
  std::vector<double> incidence_azimuths;
  for (const BrdfSample& s : table.samples) {
    if (s.missing) continue;
    if (!std::isfinite(s.value[0]) || !std::isfinite(s.value[1]) || !std::isfinite(s.value[2])) continue;
    PreparedSample p;
    p.k1 = direction_from_spherical(s.theta_i, s.phi_i);
    p.k2 = direction_from_spherical(s.theta_o, s.phi_o);
    // On or below the horizon the BRDF is not defined (and g may vanish): skip.
    if (p.k1.z <= 1e-6 || p.k2.z <= 1e-6) continue;
    p.h = half_vector(p.k1, p.k2);
    p.theta_i = s.theta_i;
    p.phi_i = wrap_angle(s.phi_i);
    p.theta_o = s.theta_o;
    p.phi_o = wrap_angle(s.phi_o);
    p.cos_d = std::clamp(p.k1.dot(p.h), 0.0, 1.0);
    p.weight = p.k1.z * p.k1.z;
    p.value = s.value;
    samples.push_back(p);
    // phi_i is meaningless at normal incidence.
    if (s.theta_i > 1e-6) incidence_azimuths.push_back(p.phi_i);
  }
  if (samples.empty()) return fail("the table has no observed samples above the horizon");
  const bool elliptical = opt.density_form == DensityForm::elliptical;
  const bool schlick = opt.amplitude == AmplitudeMode::schlick;
  if (!elliptical) {
    diag.isotropy_reason = std::string("not decided: the ") + to_string(opt.density_form) +
                           " form has no isotropic member (use density elliptical)";
  }

  try {
    report("diffuse", 0, 0, kNoObjective, 0.0);
    Clock::time_point t = Clock::now();
    FitParameters& params = result.parameters;
    params.rho_d = estimate_diffuse_albedo(table);
    const Rgb measured_floor = params.rho_d;  // the log-ratio stage's diffuse floor
    const double r_s0 = initial_r_s(opt.fresnel_range);
    params.set_schlick({r_s0, r_s0, r_s0});
    diag.timings_seconds["diffuse"] = seconds_since(t);

    const int lobe_count = opt.per_channel_lobe ? 3 : 1;
    std::vector<LobeModel> lobes(lobe_count);
    std::vector<EmState> states(lobe_count);
    std::vector<double> predictions(samples.size(), 0.0);
    // The 2-D forms start on their own grid; the elliptical form bins on a slope grid first to
    // find the lobe's principal axis and its density estimates, then moves to its t grid.
    DistributionGrid grid =
        opt.density_form == DensityForm::separable
            ? make_separable_grid(opt.theta_bins, opt.phi_bins, opt.phi_period)
            : make_rotated_grid(elliptical ? DensityForm::slope_space : opt.density_form,
                                opt.theta_bins, opt.phi_bins, 0.0);
    auto place_samples = [&] {
      for (PreparedSample& s : samples) {
        s.cell = grid.locate(s.h);
        s.value_factor = grid.value_factor(s.h);
      }
    };
    place_samples();

    EmSettings settings;
    settings.max_iterations = opt.max_inner_iterations;
    settings.tolerance = 1e-9;
    settings.prior_weight = opt.missing_mode == MissingMode::em ? 0.0 : opt.prior_weight;
    settings.impute_missing = opt.missing_mode != MissingMode::prior;
    settings.printed_appendix_update = opt.printed_appendix_update;

    // Density estimate p(h) of one sample for lobe l with the current model (sum over the
    // lobe's channels of the specular residual, over the sum of their amplitudes).
    auto density_estimate = [&](const PreparedSample& s, int l) {
      double residual = 0.0, amplitude = 0.0;
      for (int c = 0; c < 3; ++c) {
        if (lobe_count == 3 && c != l) continue;
        residual += s.value[c] - params.rho_d[c] / kPi;
        amplitude += params.amplitude(c, s.cos_d);
      }
      // Guard: F >= a >= 0; a zero amplitude carries no information about p.
      return amplitude > 1e-12 ? residual * lobes[l].inverse_factor(s) / amplitude : 0.0;
    };

    bool converged = false;
    bool rotated = false;  // slope/disk/elliptical: the axes found from the first binning
    bool resolution_noted = false;
    double last_change = INFINITY;
    bool ggx_taken = false;  // the result is the GGX refinement's (its convergence is reported)
    double binning_time = 0.0, em_time = 0.0, closed_form_time = 0.0, shadowing_time = 0.0, fresnel_time = 0.0;
    std::vector<ClosedFormFit> closed_fits;  // the previous closed-form fit per lobe
    bool ratio_refined = false;  // the axes' ratio was searched over its whole range once
    std::vector<bool> angle_settled;  // per lobe: the axes' angle stopped moving
    std::vector<ClosedFormSample> points;  // the closed form's samples (fit_closed_form)
    bool linear_rise_tried = false;  // auto: the closed form searched with n = 1 too
    // The amplitude's tie chosen by the last closed-form iteration (for the GGX refinement).
    RiseTie amplitude_tie = RiseTie::per_channel;
    bool amplitude_ratio_free = false;
    double amplitude_ratio = 1.0;
    // `warm`: the mixture continues from its EM state instead of a fresh start.
    auto run_outer = [&](ProfileShape shape, int max_outer, bool warm) -> std::optional<std::string> {
    converged = false;
    last_change = INFINITY;
    const int outer_before = diag.outer_iterations;
    for (int outer = 1; outer <= max_outer; ++outer) {
      diag.outer_iterations = outer_before + outer;
      report("binning", outer, 0, kNoObjective, (outer - 1.0) / max_outer);
      t = Clock::now();
      // The closed form is fitted to the samples themselves (closed_form_fit.h); d is binned
      // only for the first iteration's axes.
      const bool closed_form = elliptical && shape == ProfileShape::student_t && rotated;
      std::vector<ObservedDistribution> distributions;
      for (int l = 0; l < lobe_count && !closed_form; ++l) {
        std::vector<int> cells(samples.size());
        std::vector<double> values(samples.size());
        for (std::size_t i = 0; i < samples.size(); ++i) {
          cells[i] = samples[i].cell;
          values[i] = density_estimate(samples[i], l) * samples[i].value_factor;
        }
        ObservedDistribution d = bin_distribution(grid, cells, values);
        // Close the sampling pattern's interior gaps (cells between observed ones) by
        // interpolation, in every missing mode, so only the real hole is left to the model:
        // imputing them from the mixture would let its shape, not the data, fill them.
        // The elliptical profile is one smooth 1-D function: every gap between two observed
        // zeta cells is interior, however wide (UTIA's 15-degree steps leave wide ones near a
        // sharp peak), and a straight line across it is the smoothest guess.
        d = fill_interior_gaps(d, elliptical ? grid.a_count() : kGapRadius);
        distributions.push_back(std::move(d));
      }
      if (!resolution_noted && !elliptical) {
        for (const ObservedDistribution& d : distributions) {
          if (peak_is_unresolved(d)) {
            diag.notes.push_back("the observed lobe is at most 2 cells of d wide (resolution limit of "
                                 "the grid); raise --theta-bins / --phi-bins or expect a wider lobe");
            resolution_noted = true;
            break;
          }
        }
      }
      if (outer == 1 && opt.density_form != DensityForm::separable && !rotated) {
        rotated = true;
        // Align the axes with the principal axes of the lobe (phi0), once.
        ObservedDistribution summed = distributions[0];
        for (int l = 1; l < lobe_count; ++l) summed.value += distributions[l].value;
        const double phi0 = principal_axis(summed);
        if (elliptical) {
          std::vector<Vec3> half_vectors(samples.size());
          std::vector<double> estimates(samples.size());
          for (std::size_t i = 0; i < samples.size(); ++i) {
            half_vectors[i] = samples[i].h;
            double sum = 0.0;
            for (int l = 0; l < lobe_count; ++l) sum += density_estimate(samples[i], l);
            estimates[i] = sum;
          }
          const bool one_azimuth = !incidence_azimuths.empty() && single_incidence_azimuth(incidence_azimuths);
          // A table declared isotropic, or isotropic by its layout (MERL), is fitted with a
          // circle under `auto`. One phi_i alone is not enough: the half vectors of one plane of
          // incidence still cover every azimuth, and an anisotropic lobe measured there shows
          // its ellipse (brushed metal on a goniometer layout: axis ratio 6.9 found; fitted as
          // a circle its held-out error went from 0.03 to 1.1), so the data decide.
          const auto declared = table.metadata.find("isotropy_declared");
          const bool by_construction =
              opt.isotropy == Isotropy::automatic && table.isotropic &&
              (!one_azimuth || (declared != table.metadata.end() && declared->second == "yes"));
          const bool try_anisotropic = opt.isotropy != Isotropy::isotropic && !by_construction;
          const LobeAxes axes = estimate_lobe_axes(half_vectors, estimates, phi0, try_anisotropic);
          LobeAxes chosen = axes;
          const double ratio = std::max(axes.alpha_x, axes.alpha_y) / std::min(axes.alpha_x, axes.alpha_y);
          std::ostringstream why;
          if (opt.isotropy == Isotropy::isotropic) {
            why << "isotropic: requested";
          } else if (by_construction) {
            why << "isotropic: the table is "
                << (one_azimuth ? "declared isotropic" : "isotropic by its layout (or declared)");
          } else if (opt.isotropy == Isotropy::anisotropic) {
            why << "anisotropic: requested";
          } else if (ratio > kIsotropicRatio &&
                     axes.unexplained_anisotropic <= kAnisotropyGain * axes.unexplained_isotropic) {
            why << "anisotropic: an ellipse with axis ratio " << ratio << " leaves "
                << axes.unexplained_anisotropic << " of the lobe's variance unexplained, a circle "
                << axes.unexplained_isotropic;
            if (one_azimuth) why << " (one phi_i: decided from the outgoing azimuths)";
          } else {
            why << "isotropic: the best ellipse (axis ratio " << ratio << ", unexplained variance "
                << axes.unexplained_anisotropic << ") is not clearly better than a circle ("
                << axes.unexplained_isotropic << ")";
            if (one_azimuth) why << " (one phi_i: decided from the outgoing azimuths)";
          }
          const bool isotropic = why.str().rfind("isotropic", 0) == 0;
          if (isotropic) {
            const LobeAxes circle = estimate_lobe_axes(half_vectors, estimates, 0.0, false);
            chosen = circle;
          }
          diag.isotropic = isotropic;
          diag.isotropy_reason = why.str();
          grid = elliptical_grid(chosen, opt.theta_bins);
        } else {
          grid = make_rotated_grid(opt.density_form, opt.theta_bins, opt.phi_bins, phi0);
        }
        place_samples();
        --outer;  // re-bin on the new grid; the rotation does not count as an iteration
        diag.outer_iterations = outer_before + outer;
        binning_time += seconds_since(t);
        continue;
      }
      binning_time += seconds_since(t);

      t = Clock::now();
      bool any_signal = false;
      for (int l = 0; l < lobe_count; ++l) {
        if (closed_form) {
          report("closed_form", outer, 0, closed_fits.size() == static_cast<std::size_t>(lobe_count) ? closed_fits[l].error : kNoObjective,
                 (outer - 1.0 + (l + 0.5) / lobe_count) / max_outer);
          ClosedFormSettings cs;
          cs.phi0 = grid.phi0;
          cs.alpha_x = grid.alpha_x;
          cs.alpha_y = grid.alpha_y;
          cs.bounded = opt.amplitude == AmplitudeMode::bounded;
          // The rise exponent: one per model, so a lobe per channel keeps Schlick's unless the
          // linear one is requested (three lobes could choose differently). Under auto the
          // linear rise is tried once the amplitude dims towards grazing (some channel's F falls
          // by more than kDimmingShare from normal incidence to grazing: a lobe no Fresnel rise
          // describes) or was chosen before; a lobe that rises towards grazing (metals,
          // dielectrics) pays for one search only.
          cs.rise_exponents = {opt.rise_exponent == RiseExponent::linear ? kLinearRiseExponent : kSchlickRiseExponent};
          if (opt.rise_exponent == RiseExponent::automatic && !schlick && lobe_count == 1) {
            bool dims = false;
            for (int c = 0; c < 3; ++c) dims = dims || params.fresnel_rise[c] < -kDimmingShare * params.fresnel_r0[c];
            if (dims || params.fresnel_exponent == kLinearRiseExponent) {
              cs.rise_exponents.push_back(kLinearRiseExponent);
              linear_rise_tried = true;
            }
          }
          if (lobe_count == 3) cs.channels = {l};
          for (int c = 0; c < 3; ++c) cs.rho_d_max[c] = std::max(1.0, 2.0 * params.rho_d[c]);
          const bool first = closed_fits.size() != static_cast<std::size_t>(lobe_count);
          // The axes' ratio is refined on every iteration whose g comes from a fitted density
          // (never for an isotropic fit: it would break the rotation invariance): over the
          // whole range the first time, then within kRatioRefinementStep of the last value.
          cs.refine_ratio = !diag.isotropic && lobes[l].shadowing.has_value();
          if (cs.refine_ratio && ratio_refined) cs.ratio_bracket = kRatioRefinementStep;
          // The axes' angle with the ratio (never for an isotropic fit).
          // Once an iteration moved it by less than kAngleSettled the angle is kept.
          cs.refine_angle = cs.refine_ratio && !(l < static_cast<int>(angle_settled.size()) && angle_settled[l]);
          if (cs.refine_angle && ratio_refined) cs.angle_bracket = kAngleRefinementStep;
          if (!first) {
            cs.start_valid = true;
            cs.start_beta = closed_fits[l].beta;
            cs.start_nu = closed_fits[l].nu;
            cs.start_kappa = closed_fits[l].kappa;
            cs.start_angle = closed_fits[l].angle;
            cs.start_rise_exponent = closed_fits[l].rise_exponent;
          }
          points.clear();  // reused: its capacity stays across iterations
          points.reserve(samples.size());
          for (const PreparedSample& s : samples) {
            const double cos2 = s.h.z * s.h.z;
            const double scale = 1.0 / (lobes[l].inverse_factor(s) * cos2 * cos2);
            if (!std::isfinite(scale) || !(scale > 0.0)) continue;
            points.push_back({s.h, s.weight, scale, s.cos_d, s.value});
          }
          const ClosedFormFit fitted = fit_closed_form(points, cs);
          if (cs.refine_ratio && l == lobe_count - 1) ratio_refined = true;
          angle_settled.resize(lobe_count, false);
          if (cs.refine_angle && std::fabs(fitted.angle - cs.start_angle) < kAngleSettled) angle_settled[l] = true;
          if (!fitted.valid) return std::string("the closed-form profile could not be fitted");
          closed_fits.resize(lobe_count);
          closed_fits[l] = fitted;
          params.fresnel_exponent = fitted.rise_exponent;
          DensityParameters closed = to_density(
              initial_em_state(grid, Eigen::MatrixXd::Ones(grid.a_count(), grid.b_count()), 1, 1), grid);
          closed.profile = ProfileShape::student_t;
          closed.profile_beta = fitted.beta;
          closed.profile_nu = fitted.nu;
          closed.alpha_x = grid.alpha_x * std::exp(0.5 * fitted.kappa);
          closed.alpha_y = grid.alpha_y * std::exp(-0.5 * fitted.kappa);
          closed.phi0 = grid.phi0 + fitted.angle;
          closed.rho_s = 1.0;
          params.lobes.resize(lobe_count);
          params.lobes[l] = closed;
          any_signal = true;
          closed_form_time += seconds_since(t);
          t = Clock::now();
          continue;
        }
        const ObservedDistribution& d = distributions[l];
        if (!(d.mass().sum() > 0.0)) {
          // No positive specular residual for this lobe: a purely diffuse channel.
          params.lobes.resize(lobe_count);
          DensityParameters zero = to_density(initial_em_state(grid, Eigen::MatrixXd::Ones(grid.a_count(), grid.b_count()),
                                                               opt.m_components, elliptical ? 1 : opt.n_components),
                                              grid);
          zero.rho_s = 0.0;
          params.lobes[l] = zero;
          continue;
        }
        any_signal = true;
        // Half the finest cell: a narrower component is below what d can resolve.
        settings.min_a_spacing = 0.5 * *std::min_element(grid.a_widths.begin(), grid.a_widths.end());
        settings.min_b_spacing = 0.5 * *std::min_element(grid.b_widths.begin(), grid.b_widths.end());
        // Elliptical: the b axis is one periodic cell and v one component as wide as the
        // period, i.e. flat (its wrapped Gaussian varies by ~1e-9 over the cell).
        if (elliptical) settings.min_b_spacing = grid.b_period;
        const int n_count = elliptical ? 1 : opt.n_components;
        if (outer == 1 && !warm) {
          states[l] = best_initial_em_state(d, opt.m_components, n_count, settings);
          states[l].u.spacing = std::max(states[l].u.spacing, settings.min_a_spacing);
          states[l].v.spacing = std::max(states[l].v.spacing, settings.min_b_spacing);
        }
        const EmReport em = run_em(d, states[l], settings, [&](int inner, double objective) {
          report("em", outer, inner, objective,
                 (outer - 1.0 + static_cast<double>(inner) / opt.max_inner_iterations) / max_outer);
          return true;
        });
        diag.inner_iterations += em.iterations;
        diag.objective_trace.insert(diag.objective_trace.end(), em.objective_trace.begin(),
                                    em.objective_trace.end());
        if (em.failed) return em.reason + " (outer iteration " + std::to_string(outer) + ")";
        params.lobes.resize(lobe_count);
        params.lobes[l] = to_density(states[l], grid);
      }
      em_time += seconds_since(t);
      if (!any_signal) {
        diag.notes.push_back("no specular signal above the diffuse level: the fit is purely diffuse");
      }

      t = Clock::now();
      for (int l = 0; l < lobe_count; ++l) {
        lobes[l].density.emplace(params.lobes[l]);
        lobes[l].shadowing.emplace(*lobes[l].density);
      }
      shadowing_time += seconds_since(t);

      t = Clock::now();
      std::vector<FresnelAccumulator> accumulators(3);
      std::vector<AmplitudeAccumulator> amplitude_accumulators(3);
      std::vector<double> lobe_values(samples.size() * lobe_count);
      // The closed form chose the exponent with its shape; the mixture's is the requested one.
      if (!closed_form) {
        params.fresnel_exponent =
            opt.rise_exponent == RiseExponent::linear ? kLinearRiseExponent : kSchlickRiseExponent;
      }
      const double rise_exponent = params.fresnel_exponent;
      for (std::size_t i = 0; i < samples.size(); ++i) {
        const PreparedSample& s = samples[i];
        for (int l = 0; l < lobe_count; ++l) lobe_values[i * lobe_count + l] = lobes[l].lobe_factor(s);
        const double rise = rise_term(s.cos_d, rise_exponent);
        for (int c = 0; c < 3; ++c) {
          const double k = lobe_values[i * lobe_count + (lobe_count == 3 ? c : 0)];
          if (schlick) {
            accumulators[c].add(s.value[c], k, rise, s.weight);
          } else {
            amplitude_accumulators[c].add(s.value[c], k, rise, s.weight);
          }
        }
      }
      std::array<AmplitudeDiffuseFit, 3> free_fits{};
      for (int c = 0; c < 3; ++c) {
        // rho_d stays at the robust separation's value: refitting it jointly with the amplitude
        // feeds back through the lobe (the residual's floor is already part of the binned d, so
        // the joint optimum lowers rho_d further and lets the grazing rise grow; measured on
        // noisy goniometer-like data: rho_d 0.234 -> 0.228, b 6.8 -> 10.2 for a truth of 0.25, 0).
        if (schlick) {
          const FresnelFit fit = fit_fresnel_and_diffuse(accumulators[c], opt.fresnel_range, false,
                                                         params.rho_d[c]);
          params.rho_d[c] = fit.rho_d;
          params.fresnel_r0[c] = fit.r_s;
          params.fresnel_rise[c] = 1.0 - fit.r_s;
        } else {
          AmplitudeAccumulator& acc = amplitude_accumulators[c];
          const bool bounded = opt.amplitude == AmplitudeMode::bounded;
          if (shape == ProfileShape::student_t) {
            // The closed form ties the lobe's tail to its core, so the diffuse floor is fitted
            // with the amplitude: the separation's estimate is biased by the tail it cannot see
            // (plastic on a goniometer layout: rho_d 0.4511 for 0.45, which shifted nu and b
            // and put 3 % on a held-out incidence; fitted jointly, 0.4500).
            const AmplitudeDiffuseFit fit = fit_amplitude_and_diffuse(acc, bounded, std::max(1.0, 2.0 * params.rho_d[c]));
            free_fits[c] = fit;
            params.rho_d[c] = fit.rho_d;
            params.fresnel_r0[c] = fit.amplitude.normal;
            params.fresnel_rise[c] = fit.amplitude.rise;
          } else {
            acc.set_rho_d(params.rho_d[c]);
            const AmplitudeFit fit = fit_amplitude(acc, bounded);
            params.fresnel_r0[c] = fit.normal;
            params.fresnel_rise[c] = fit.rise;
          }
        }
      }
      if (!schlick && shape == ProfileShape::student_t) {
        // The rise tied across channels, b_c = r (1 - a_c), unless the free rises fit the
        // samples clearly better (fresnel_fit.h, fit_shared_rise): far from grazing b is the
        // least determined number (plastic, noisy, goniometer layout: b_g 1.15 for 0.96, 8 % on
        // a held-out incidence).
        Rgb rho_d_max{};
        double free_error = 0.0;
        for (int c = 0; c < 3; ++c) {
          rho_d_max[c] = std::max(1.0, 2.0 * params.rho_d[c]);
          free_error += free_fits[c].amplitude.error;
        }
        std::array<AmplitudeAccumulator, 3> accs = {amplitude_accumulators[0], amplitude_accumulators[1],
                                                   amplitude_accumulators[2]};
        const bool bounded = opt.amplitude == AmplitudeMode::bounded;
        SharedRiseFit shared = fit_shared_rise(accs, {0, 1, 2}, bounded, rho_d_max);
        // The simplest that fits: Schlick's rise (r = 1) if it is within the tolerance of the
        // shared one, the shared one if it is within the tolerance of the free rises.
        const SharedRiseFit schlick_rise = fit_shared_rise_at(accs, {0, 1, 2}, bounded, rho_d_max, 1.0);
        const bool is_schlick = rise_exponent == kSchlickRiseExponent && schlick_rise.valid && shared.valid &&
                                schlick_rise.error <= (1.0 + kSharedRiseTolerance) * shared.error;
        if (is_schlick) shared = schlick_rise;
        std::ostringstream why;
        amplitude_tie = RiseTie::per_channel;
        if (shared.valid && shared.error <= (1.0 + kSharedRiseTolerance) * free_error) {
          amplitude_tie = RiseTie::ratio;
          amplitude_ratio_free = !is_schlick;
          amplitude_ratio = is_schlick ? 1.0 : shared.ratio;
          for (int c = 0; c < 3; ++c) {
            params.rho_d[c] = shared.channels[c].rho_d;
            params.fresnel_r0[c] = shared.channels[c].amplitude.normal;
            params.fresnel_rise[c] = shared.channels[c].amplitude.rise;
          }
          why << (is_schlick ? "Schlick's rise: b_c = 1 - a_c" : "shared rise: b_c = r (1 - a_c), r = ")
              << (is_schlick ? std::string() : std::to_string(shared.ratio)) << "; weighted squared error "
              << shared.error << " against " << free_error << " with a free rise per channel";
        } else {
          why << "free rise per channel: weighted squared error " << free_error << " against "
              << shared.error << " with a shared rise (ratio " << shared.ratio << ")";
        }
        diag.amplitude_reason = why.str() + rise_exponent_reason(opt, rise_exponent, closed_form, linear_rise_tried);
      } else if (!schlick) {
        diag.amplitude_reason = "free rise per channel" + rise_exponent_reason(opt, rise_exponent, closed_form, linear_rise_tried);
      } else {
        diag.amplitude_reason = "schlick";
      }
      // Convergence: relative RMS change of the model's predictions at the samples.
      double change = 0.0, norm = 0.0;
      for (std::size_t i = 0; i < samples.size(); ++i) {
        const PreparedSample& s = samples[i];
        double predicted = 0.0;
        for (int c = 0; c < 3; ++c) {
          const double k = lobe_values[i * lobe_count + (lobe_count == 3 ? c : 0)];
          predicted += params.rho_d[c] / kPi + k * params.amplitude(c, s.cos_d);
        }
        change += (predicted - predictions[i]) * (predicted - predictions[i]) * s.weight;
        norm += predicted * predicted * s.weight;
        predictions[i] = predicted;
      }
      fresnel_time += seconds_since(t);
      if (!std::isfinite(change) || !std::isfinite(norm)) {
        return "non-finite model predictions at outer iteration " + std::to_string(outer);
      }
      if (outer > 1 && norm > 0.0) last_change = std::sqrt(change / norm);
      if (outer > 1 && norm > 0.0 && last_change < opt.tolerance) {
        converged = true;
        break;
      }
      if (!any_signal) {
        last_change = 0.0;
        converged = true;
        break;
      }
    }
    return std::nullopt;
    };

    // Weighted squared error of a model over the samples (cos^2 weights), over the weighted sum
    // of values^2: the measure the closed form and the GGX refinement minimise.
    auto weighted_error = [&](const FitParameters& candidate) {
      const FittedBrdf brdf(candidate);
      double error = 0.0, norm = 0.0;
      for (const PreparedSample& s : samples) {
        const Rgb f = *brdf.evaluate(s.k1, s.k2);
        for (int c = 0; c < 3; ++c) {
          error += s.weight * (f[c] - s.value[c]) * (f[c] - s.value[c]);
          norm += s.weight * s.value[c] * s.value[c];
        }
      }
      return norm > 0.0 ? error / norm : 0.0;
    };
    // Tail index: the closed form's lobe refined as GGX (ggx_refinement.h) and kept under `auto`
    // when it fits the samples within kGgxTolerance of the free tail.
    auto try_ggx = [&]() {
      if (opt.tail_index == TailIndex::free) {
        diag.tail_reason = "nu free: requested";
        return;
      }
      if (lobe_count != 1 || schlick || params.lobes.size() != 1 || !(params.lobes[0].rho_s > 0.0) ||
          params.lobes[0].profile != ProfileShape::student_t) {
        diag.tail_reason = lobe_count != 1 ? "nu free: GGX is tried for one lobe, not one per channel"
                           : schlick       ? "nu free: GGX is not tried with the Schlick R_s grid"
                                           : "nu free: no specular lobe";
        return;
      }
      if (params.fresnel_exponent != kSchlickRiseExponent) {
        diag.tail_reason = "nu free: the linear rise was taken (GGX is tried with Schlick's rise)";
        return;
      }
      const auto t0 = Clock::now();
      const DensityParameters& lobe = params.lobes[0];
      // The simplest amplitude first, Schlick's rise (b_c = 1 - a_c); the tie the closed form
      // chose (a shared r, or a free rise per channel) only replaces it when it lowers the
      // error by more than kSharedRiseTolerance, as in the closed form's own choice. That
      // choice was made with the Student-t's shape, whose small misfit a freer rise absorbs (a
      // GGX plastic: r = 1.00001); refined as GGX the shape is exact and Schlick's rise is again
      // the simplest that fits.
      GgxRefinementSettings gs;
      gs.isotropic = diag.isotropic;
      gs.rise_exponent = params.fresnel_exponent;
      gs.tie = RiseTie::ratio;
      gs.refine_ratio = false;
      gs.bounded = opt.amplitude == AmplitudeMode::bounded;
      for (int c = 0; c < 3; ++c) gs.rho_d_max[c] = std::max(1.0, 2.0 * params.rho_d[c]);
      const double free_error = weighted_error(params);
      if (opt.tail_index != TailIndex::ggx) gs.screen_error = (1.0 + kGgxScreen) * free_error;
      GgxRefinementStart from;
      from.alpha_x = ggx_alpha_from_student_t(lobe.alpha_x, lobe.profile_beta, lobe.profile_nu);
      from.alpha_y = ggx_alpha_from_student_t(lobe.alpha_y, lobe.profile_beta, lobe.profile_nu);
      from.phi0 = lobe.phi0;
      from.ratio = 1.0;
      GgxRefinement ggx = refine_ggx(samples, from, gs);
      GgxRefinementSettings kept_settings = gs;
      std::string tie = "Schlick's rise, b_c = 1 - a_c";
      // Nothing beats an error at rounding, and a screened-out GGX stays out.
      if ((amplitude_tie != RiseTie::ratio || amplitude_ratio_free) && !ggx.screened_out &&
          !(ggx.valid && ggx.error <= kRoundingError)) {
        GgxRefinementSettings richer = gs;
        richer.tie = amplitude_tie;
        richer.refine_ratio = amplitude_ratio_free;
        GgxRefinementStart near = from;
        if (ggx.valid) {
          near.alpha_x = ggx.alpha_x;
          near.alpha_y = ggx.alpha_y;
          near.phi0 = ggx.phi0;
        }
        const GgxRefinement rich = refine_ggx(samples, near, richer);
        // Errors below kRoundingError are the arithmetic's, not the fit's: they compare equal.
        if (rich.valid && (!ggx.valid || std::max(rich.error, kRoundingError) * (1.0 + kSharedRiseTolerance) <
                                             std::max(ggx.error, kRoundingError))) {
          ggx = rich;
          kept_settings = richer;
          tie = amplitude_tie == RiseTie::ratio ? "shared rise, b_c = r (1 - a_c), r = " + std::to_string(rich.ratio)
                                                : std::string("free rise per channel");
        }
      }
      std::ostringstream why;
      if (ggx.screened_out) {
        why << "nu free: as GGX the weighted squared error on a subset of the samples is " << ggx.error
            << ", more than " << 1.0 + kGgxScreen << " times the " << free_error << " with nu = " << lobe.profile_nu;
      } else if (!ggx.valid) {
        why << "nu free (" << lobe.profile_nu << "): the GGX refinement gave no admissible amplitude";
      } else {
        // The model with a refinement's lobe (GGX: beta 1, nu 1), rho_d and amplitude; an
        // isotropic lobe keeps its angle (it has none that matters).
        const double kept_phi0 = lobe.phi0;
        auto with_refined = [&](const GgxRefinement& refined) {
          FitParameters model = params;
          DensityParameters& g = model.lobes[0];
          g.profile_beta = 1.0;
          g.profile_nu = 1.0;
          g.alpha_x = refined.alpha_x;
          g.alpha_y = refined.alpha_y;
          g.phi0 = gs.isotropic ? kept_phi0 : refined.phi0;
          model.rho_d = refined.rho_d;
          model.fresnel_r0 = refined.normal;
          model.fresnel_rise = refined.rise;
          return model;
        };
        const FitParameters candidate = with_refined(ggx);
        // The refinement's error is this measure of the GGX model (its residuals are the
        // fitted BRDF's at the samples).
        const double ggx_error = ggx.error;
        const bool take = opt.tail_index == TailIndex::ggx || ggx_error <= (1.0 + kGgxTolerance) * free_error;
        why << (take ? "GGX (nu = 1)" : "nu free") << ": weighted squared error " << ggx_error
            << " as GGX against " << free_error << " with nu = " << lobe.profile_nu
            << (opt.tail_index == TailIndex::ggx ? " (GGX requested)" : "") << "; GGX amplitude: " << tie;
        if (take) {
          params = candidate;
          diag.amplitude_reason = tie + " (fitted with the GGX lobe; with the Student-t lobe before it: " +
                                  diag.amplitude_reason + ")";
          // The result is the refinement's, so is its convergence: the outer loop's last change
          // describes the Student-t model it replaced.
          if (!converged) {
            why << "; the outer loop before it stopped at its cap (";
            if (std::isfinite(last_change)) {
              why << "predictions still changing by " << last_change;
            } else {
              why << "a single outer iteration, no change measured";
            }
            why << "), the refinement replaces its result";
          }
          ggx_taken = true;
          last_change = ggx.last_change;
          converged = ggx.last_change < opt.tolerance;
          // Noisy samples: refit with each sample's weight divided by its noise variance,
          // estimated from this fit's residuals (noise_model.h, docs/method.md 2.5.3).
          if (opt.noise_weighting != NoiseWeighting::off && !(ggx.error <= kRoundingError)) {
            const NoiseEstimate noise = estimate_noise(samples, FittedBrdf(params));
            if (noise.noise.valid) {
              GgxRefinementSettings weighted_settings = kept_settings;
              weighted_settings.screen_error = std::numeric_limits<double>::infinity();
              GgxRefinementStart near;
              near.alpha_x = ggx.alpha_x;
              near.alpha_y = ggx.alpha_y;
              near.phi0 = ggx.phi0;
              near.ratio = ggx.ratio;
              const GgxRefinement weighted = refine_ggx(samples, near, weighted_settings, noise.weights);
              diag.noise.additive_sigma = noise.noise.additive_sigma;
              diag.noise.relative_sigma = noise.noise.relative_sigma;
              diag.noise.estimated = true;
              // Kept when it still reproduces the samples by the metric's own weight within
              // kGgxTolerance of the unweighted fit: noise costs it a fraction of that, a
              // systematic misfit the variance model mistook for noise more.
              std::string verdict = "not refitted (no admissible amplitude)";
              if (weighted.valid) {
                const FitParameters refitted = with_refined(weighted);
                const double refitted_error = weighted_error(refitted);
                std::ostringstream said;
                if (refitted_error <= (1.0 + kGgxTolerance) * ggx.error) {
                  params = refitted;
                  diag.noise.weighted = true;
                  last_change = weighted.last_change;
                  converged = weighted.last_change < opt.tolerance;
                  said << "refitted";
                } else {
                  said << "not refitted (the noise-weighted fit's weighted squared error " << refitted_error
                       << " is more than " << 100.0 * kGgxTolerance << " % above the unweighted " << ggx.error << ")";
                }
                verdict = said.str();
              }
              why << "; " << verdict
                  << " with each sample's weight over its noise variance, estimated from the residuals as ("
                  << noise.noise.additive_sigma << ")^2 + (" << noise.noise.relative_sigma << " f)^2";
            }
          }
        }
      }
      diag.tail_reason = why.str();
      diag.timings_seconds["ggx"] = seconds_since(t0);
    };

    // The profile: the mixture, the closed form, or (auto) the closed form first and the mixture
    // only when the closed form misses the observed samples by more than kClosedFormAdequate;
    // the mixture then replaces it only when its observed error is clearly lower
    // (kProfileTolerance).
    const bool try_closed = elliptical && opt.profile != ProfileMode::mixture;
    const bool try_mixture = !elliptical || opt.profile != ProfileMode::student_t;
    std::optional<FitQuality> chosen_quality;
    if (try_closed && !try_mixture) {
      if (auto failure = run_outer(ProfileShape::student_t, opt.max_outer_iterations, false)) return fail(*failure);
      try_ggx();
      diag.profile_reason = "student-t: requested";
    } else if (!try_closed) {
      if (auto failure = run_outer(ProfileShape::mixture, opt.max_outer_iterations, false)) return fail(*failure);
      if (elliptical) {
        const bool has_signal = std::any_of(params.lobes.begin(), params.lobes.end(),
                                            [](const DensityParameters& lobe) { return lobe.rho_s > 0.0; });
        diag.profile_reason = has_signal ? "mixture: requested" : "mixture: no specular signal";
      }
    } else {
      const FitParameters start_params = params;  // rho_d from the separation, the first amplitude
      pass_span = 0.6;
      const std::optional<std::string> closed_failure =
          run_outer(ProfileShape::student_t, opt.max_outer_iterations, false);
      if (!closed_failure) try_ggx();
      t = Clock::now();
      std::optional<FitQuality> closed_quality;
      if (!closed_failure) closed_quality = assess_fit_quality(table, FittedBrdf(params));
      const bool has_signal = !closed_failure &&
                              std::any_of(params.lobes.begin(), params.lobes.end(),
                                          [](const DensityParameters& lobe) { return lobe.rho_s > 0.0; });
      std::ostringstream why;
      if (closed_quality && !has_signal) {
        why << "student-t: no specular signal";
        chosen_quality = closed_quality;
      } else if (closed_quality && closed_quality->rel_rms_cos <= kClosedFormAdequate) {
        why << "student-t (beta " << params.lobes[0].profile_beta << ", nu " << params.lobes[0].profile_nu
            << "): observed relative RMS " << closed_quality->rel_rms_cos << " (within "
            << kClosedFormAdequate << ", the mixture was not tried)";
        chosen_quality = closed_quality;
      } else {
        // The mixture from the start (its own rho_d and amplitude; the axes and isotropy kept),
        // first for kAutoMixtureIterations, then for the rest of its budget only if it is kept.
        const FitParameters closed_params = params;
        const bool closed_converged = converged;
        const double closed_change = last_change;
        const bool closed_ggx = ggx_taken;
        ggx_taken = false;
        const int closed_outer = diag.outer_iterations;
        params = start_params;
        for (int l = 0; l < lobe_count; ++l) {
          lobes[l].density.reset();
          lobes[l].shadowing.reset();
        }
        diag.outer_iterations = 0;
        pass_start = 0.6;
        pass_span = 0.3;
        const int mixture_budget = std::min(kAutoMixtureIterations, opt.max_outer_iterations);
        if (auto failure = run_outer(ProfileShape::mixture, mixture_budget, false)) return fail(*failure);
        const FitQuality mixture_quality = assess_fit_quality(table, FittedBrdf(params));
        pass_start = 0.9;
        pass_span = 0.1;
        if (closed_quality &&
            closed_quality->rel_rms_cos <= (1.0 + kProfileTolerance) * mixture_quality.rel_rms_cos) {
          why << "student-t (beta " << closed_params.lobes[0].profile_beta << ", nu "
              << closed_params.lobes[0].profile_nu << "): observed relative RMS " << closed_quality->rel_rms_cos
              << " against the mixture's " << mixture_quality.rel_rms_cos
              << " (the closed form is kept unless the mixture is more than " << 100.0 * kProfileTolerance
              << "% better)";
          params = closed_params;
          converged = closed_converged;
          last_change = closed_change;
          ggx_taken = closed_ggx;
          diag.outer_iterations = closed_outer;
          chosen_quality = closed_quality;
        } else {
          chosen_quality = mixture_quality;
          if (!converged && mixture_budget < opt.max_outer_iterations) {
            // The rest of the mixture's budget, from its own state.
            if (auto more = run_outer(ProfileShape::mixture, opt.max_outer_iterations - mixture_budget, true)) {
              return fail(*more);
            }
            chosen_quality = assess_fit_quality(table, FittedBrdf(params));
          }
          why << "mixture: observed relative RMS " << chosen_quality->rel_rms_cos;
          if (chosen_quality->rel_rms_cos != mixture_quality.rel_rms_cos) {
            why << " (after " << mixture_budget << " outer iterations " << mixture_quality.rel_rms_cos << ")";
          }
          if (closed_quality) {
            why << " against the closed form's " << closed_quality->rel_rms_cos;
          } else {
            why << " (the closed form failed: " << *closed_failure << ")";
          }
        }
      }
      diag.profile_reason = why.str();
      diag.timings_seconds["profile"] = seconds_since(t);
    }

    // Measurements: the robust log-ratio stage, kept only when it predicts held-out rows
    // clearly better (log_ratio_stage.h); its fit replaces the pipeline's and its convergence.
    if (apply_log_ratio_stage(samples, opt, measured_floor, params, diag)) {
      chosen_quality.reset();
      ggx_taken = false;
      converged = diag.log_ratio.converged;
      last_change = converged ? 0.0 : INFINITY;
    }
    for (std::size_t l = 0; l < params.lobes.size(); ++l) {
      const DensityParameters& lobe = params.lobes[l];
      if (!(lobe.rho_s > 0.0)) continue;
      if (lobe.form == DensityForm::elliptical && lobe.profile == ProfileShape::student_t) continue;
      // The floors of EM (see EmSettings) are active: the lobe is as narrow as the grid allows.
      if (lobe.u.spacing <= settings.min_a_spacing * (1.0 + 1e-9) ||
          (!elliptical && lobe.v.spacing <= settings.min_b_spacing * (1.0 + 1e-9))) {
        diag.notes.push_back("lobe " + std::to_string(l) +
                             " is at the resolution limit of d (a spacing equals half the finest "
                             "cell); raise --theta-bins / --phi-bins for a sharper lobe");
      }
    }
    if (schlick) {
      for (int c = 0; c < 3; ++c) {
        const double r_s = params.fresnel_r0[c];
        const bool metal = r_s >= 0.5 - 1e-12 && r_s <= 0.9 + 1e-12;
        const bool dielectric = r_s >= 0.02 - 1e-12 && r_s <= 0.2 + 1e-12;
        const bool inside = opt.fresnel_range == FresnelRange::metal        ? metal
                            : opt.fresnel_range == FresnelRange::dielectric ? dielectric
                                                                            : metal || dielectric;
        if (!inside) diag.notes.push_back(format_r_s_note(c, r_s, opt.fresnel_range));
      }
    }
    check_amplitude_bound(params, diag);
    diag.timings_seconds["binning"] = binning_time;
    diag.timings_seconds["em"] = em_time;
    if (closed_form_time > 0.0) diag.timings_seconds["closed_form"] = closed_form_time;
    diag.timings_seconds["shadowing"] = shadowing_time;
    diag.timings_seconds["fresnel"] = fresnel_time;
    diag.status = converged ? FitStatus::converged : FitStatus::iteration_cap;
    diag.quality.last_relative_change = std::isfinite(last_change) ? last_change : 1.0;
    diag.quality.still_moving = !converged;
    if (!converged) {
      std::ostringstream why;
      why << (diag.log_ratio.taken ? std::string("log-ratio stage's iteration limit")
              : ggx_taken        ? std::string("GGX refinement's iteration limit")
                                 : "outer iteration cap (" + std::to_string(opt.max_outer_iterations) + ")")
          << " reached with the predictions still changing by " << diag.quality.last_relative_change
          << " (relative RMS; tolerance " << opt.tolerance << "); the result is usable";
      diag.reason = why.str();
    }
    t = Clock::now();
    {
      const FitQuality assessed = chosen_quality ? *chosen_quality : assess_fit_quality(table, FittedBrdf(params));
      const double change_kept = diag.quality.last_relative_change;
      const bool moving_kept = diag.quality.still_moving;
      diag.quality = assessed;
      diag.quality.last_relative_change = change_kept;
      diag.quality.still_moving = moving_kept;
      diag.verdict = judge_fit(table, params, diag.quality);
    }
    diag.timings_seconds["quality"] = seconds_since(t);
    pass_start = 0.0;
    pass_span = 1.0;
    report("done", diag.outer_iterations, 0, diag.objective_trace.empty() ? kNoObjective : diag.objective_trace.back(), 1.0);
  } catch (const Cancelled&) {
    throw;
  } catch (const std::exception& e) {
    // Numerical trouble (e.g. a density the model classes reject) is a failed result.
    return fail(std::string("numerical failure: ") + e.what());
  }
  diag.timings_seconds["total"] = seconds_since(start);
  return result;
}

}  // namespace

}  // namespace brdfmap
