// fit_brdf: the outer loop of the MAP-EM reconstruction (METHOD.md section 2):
//   1. rho_d from the robust separation (diffuse_separation.h);
//   2. bin the specular residual, converted to a density estimate with the current <h.n>, g
//      and F, onto the grid of d (observed_distribution.h);
//   3. re-fit the density to d by MAP-EM (em_fitter.h), warm-started from the previous fit;
//   4. recompute <h.n> and g (shadowing_table.h) and fit R_s and rho_d per channel
//      (fresnel_fit.h); repeat 2-4 until the model's predictions at the samples change by less
//      than `tolerance` (relative RMS), or the outer iteration cap.
#include "fit/fitter.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <optional>
#include <sstream>
#include <vector>

#include "fit/diffuse_separation.h"
#include "fit/em_fitter.h"
#include "fit/fresnel_fit.h"
#include "fit/observed_distribution.h"
#include "math/errors.h"
#include "model/fresnel.h"
#include "model/microfacet_density.h"
#include "model/shadowing_table.h"

namespace brdfmap {

namespace {

using Clock = std::chrono::steady_clock;

// Interior gaps up to 2 x 4 cells wide are closed in prior mode (fill_interior_gaps).
constexpr int kGapRadius = 4;

double seconds_since(Clock::time_point start) {
  return std::chrono::duration<double>(Clock::now() - start).count();
}

/// One observed sample, with everything that does not change across outer iterations.
struct PreparedSample {
  Vec3 k1, k2, h;
  double theta_i = 0.0, phi_i = 0.0, theta_o = 0.0, phi_o = 0.0;
  double cos_d = 1.0;         ///< k1.h
  double schlick_term = 0.0;  ///< (1 - k1.h)^5
  double weight = 0.0;        ///< cos^2 theta_i: the weighting of the accuracy metric (METHOD 5)
  double value_factor = 1.0;  ///< p -> value stored on the grid of d
  Rgb value{};
  int cell = -1;
};

/// The current density of each lobe with its normalisers; empty before the first EM.
struct LobeModel {
  std::optional<MicrofacetDensity> density;
  std::optional<ShadowingTable> shadowing;
  std::optional<MixtureLookup> u_lookup, v_lookup;  ///< fast u, v for the per-sample passes

  /// p(h) through the lookups (same value as density->evaluate up to ~1e-5 of the peak).
  double fast_density(const Vec3& h) const {
    const DensityParameters& p = density->parameters();
    // Same horizon guard as MicrofacetDensity::evaluate.
    if (h.z < 1e-3) return 0.0;
    if (p.form == DensityForm::separable) {
      const Spherical s = spherical_from_direction(h);
      return p.rho_s * (*u_lookup)(s.theta) * (*v_lookup)(s.phi);
    }
    const SlopeCoordinates xy = p.form == DensityForm::projected_disk ? disk_coordinates(h, p.phi0)
                                                                       : slope_coordinates(h, p.phi0);
    const double jacobian = p.form == DensityForm::projected_disk ? 1.0 : 1.0 / (h.z * h.z * h.z);
    return p.rho_s * (*u_lookup)(xy.x) * (*v_lookup)(xy.y) * jacobian;
  }

  /// 4 g(k1) g(k2) / <h.n>: the factor turning a specular value / F into p(h). Before the
  /// first fit, the sharp-lobe limit g(k) = (k.n) <h.n> with <h.n> = 1.
  double inverse_factor(const PreparedSample& s) const {
    if (!shadowing || !(shadowing->mean_cosine() > 0.0)) return 4.0 * s.k1.z * s.k2.z;
    return 4.0 * shadowing->g_at(s.theta_i, s.phi_i) * shadowing->g_at(s.theta_o, s.phi_o) /
           shadowing->mean_cosine();
  }
  /// K = p <h.n> / (4 g g), the specular value divided by F.
  double lobe_factor(const PreparedSample& s) const {
    if (!density || !shadowing || !(shadowing->mean_cosine() > 0.0)) return 0.0;
    const double value = fast_density(s.h) / inverse_factor(s);
    return std::isfinite(value) ? value : 0.0;
  }
};

double initial_r_s(FresnelRange range) { return range == FresnelRange::metal ? 0.7 : 0.05; }

DensityParameters to_density(const EmState& state, DensityForm form, double phi0) {
  DensityParameters p;
  p.form = form;
  p.rho_s = state.rho_s;
  p.u = {state.u.weights, state.u.offset, state.u.spacing, state.u.period};
  p.v = {state.v.weights, state.v.offset, state.v.spacing, state.v.period};
  p.phi0 = form == DensityForm::separable ? 0.0 : phi0;
  return p;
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

}  // namespace

FitResult fit_brdf(const BrdfTable& table, const FitOptions& options,
                   const ProgressCallback& progress) {
  const Clock::time_point start = Clock::now();
  FitResult result;
  const FitOptions opt = resolve_quality_preset(options);  // throws InvalidArgument
  result.options = opt;
  FitDiagnostics& diag = result.diagnostics;
  diag.observed_samples = table.observed_count();
  diag.missing_samples = table.missing_count();
  auto report = [&](const char* stage, int outer, int inner, double objective, double fraction) {
    if (!progress) return;
    FitProgress p{stage, outer, inner, objective, fraction};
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
    const double m = 1.0 - p.cos_d;
    p.schlick_term = m * m * m * m * m;
    p.weight = p.k1.z * p.k1.z;
    p.value_factor = DistributionGrid::value_factor(opt.density_form, p.h);
    p.value = s.value;
    samples.push_back(p);
  }
  if (samples.empty()) return fail("the table has no observed samples above the horizon");

  try {
    report("diffuse", 0, 0, 0.0, 0.0);
    Clock::time_point t = Clock::now();
    FitParameters& params = result.parameters;
    params.rho_d = estimate_diffuse_albedo(table);
    const double r_s0 = initial_r_s(opt.fresnel_range);
    params.fresnel_r0 = {r_s0, r_s0, r_s0};
    diag.timings_seconds["diffuse"] = seconds_since(t);

    const int lobe_count = opt.per_channel_lobe ? 3 : 1;
    std::vector<LobeModel> lobes(lobe_count);
    std::vector<EmState> states(lobe_count);
    std::vector<double> predictions(samples.size(), 0.0);
    DistributionGrid grid = opt.density_form == DensityForm::separable
                                ? make_separable_grid(opt.theta_bins, opt.phi_bins, opt.phi_period)
                                : make_rotated_grid(opt.density_form, opt.theta_bins, opt.phi_bins, 0.0);
    for (PreparedSample& s : samples) s.cell = grid.locate(s.h);

    EmSettings settings;
    settings.max_iterations = opt.max_inner_iterations;
    settings.tolerance = 1e-9;
    settings.prior_weight = opt.missing_mode == MissingMode::em ? 0.0 : opt.prior_weight;
    settings.impute_missing = opt.missing_mode != MissingMode::prior;
    settings.printed_appendix_update = opt.printed_appendix_update;

    bool converged = false;
    bool rotated = false;  // slope form: phi0 found from the first binning
    bool resolution_noted = false;
    double binning_time = 0.0, em_time = 0.0, shadowing_time = 0.0, fresnel_time = 0.0;
    for (int outer = 1; outer <= opt.max_outer_iterations; ++outer) {
      diag.outer_iterations = outer;
      report("binning", outer, 0, 0.0, (outer - 1.0) / opt.max_outer_iterations);
      t = Clock::now();
      std::vector<ObservedDistribution> distributions;
      for (int l = 0; l < lobe_count; ++l) {
        std::vector<int> cells(samples.size());
        std::vector<double> values(samples.size());
        for (std::size_t i = 0; i < samples.size(); ++i) {
          const PreparedSample& s = samples[i];
          const double factor = lobes[l].inverse_factor(s);
          double residual = 0.0, fresnel = 0.0;
          for (int c = 0; c < 3; ++c) {
            if (lobe_count == 3 && c != l) continue;
            residual += s.value[c] - params.rho_d[c] / kPi;
            fresnel += schlick_fresnel(params.fresnel_r0[c], s.cos_d);
          }
          cells[i] = s.cell;
          // Guard: F >= R_s >= 0; a zero F (R_s = 0 at normal incidence) carries no information.
          values[i] = fresnel > 1e-12 ? residual * factor / fresnel * s.value_factor : 0.0;
        }
        ObservedDistribution d = bin_distribution(grid, cells, values);
        // prior mode counts unobserved cells as zeros: close the sampling pattern's interior
        // gaps first so only the real hole is empty (em / both impute them from the model).
        if (opt.missing_mode == MissingMode::prior) d = fill_interior_gaps(d, kGapRadius);
        distributions.push_back(std::move(d));
      }
      if (!resolution_noted) {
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
        // Align the slope axes with the principal axes of the lobe (phi0), once.
        ObservedDistribution summed = distributions[0];
        for (int l = 1; l < lobe_count; ++l) summed.value += distributions[l].value;
        const double phi0 = principal_axis(summed);
        grid = make_rotated_grid(opt.density_form, opt.theta_bins, opt.phi_bins, phi0);
        for (PreparedSample& s : samples) s.cell = grid.locate(s.h);
        --outer;  // re-bin on the rotated grid; the rotation does not count as an iteration
        diag.outer_iterations = outer;
        binning_time += seconds_since(t);
        continue;
      }
      binning_time += seconds_since(t);

      t = Clock::now();
      bool any_signal = false;
      for (int l = 0; l < lobe_count; ++l) {
        const ObservedDistribution& d = distributions[l];
        if (!(d.mass().sum() > 0.0)) {
          // No positive specular residual for this lobe: a purely diffuse channel.
          params.lobes.resize(lobe_count);
          DensityParameters zero = to_density(initial_em_state(grid, Eigen::MatrixXd::Ones(grid.a_count(), grid.b_count()),
                                                               opt.m_components, opt.n_components),
                                              opt.density_form, grid.phi0);
          zero.rho_s = 0.0;
          params.lobes[l] = zero;
          continue;
        }
        any_signal = true;
        // Half the finest cell: a narrower component is below what d can resolve.
        settings.min_a_spacing = 0.5 * *std::min_element(grid.a_widths.begin(), grid.a_widths.end());
        settings.min_b_spacing = 0.5 * *std::min_element(grid.b_widths.begin(), grid.b_widths.end());
        if (outer == 1) states[l] = best_initial_em_state(d, opt.m_components, opt.n_components, settings);
        if (outer == 1) {
          for (EmState* s : {&states[l]}) {
            s->u.spacing = std::max(s->u.spacing, settings.min_a_spacing);
            s->v.spacing = std::max(s->v.spacing, settings.min_b_spacing);
          }
        }
        const EmReport em = run_em(d, states[l], settings, [&](int inner, double objective) {
          report("em", outer, inner, objective,
                 (outer - 1.0 + static_cast<double>(inner) / opt.max_inner_iterations) /
                     opt.max_outer_iterations);
          return true;
        });
        diag.inner_iterations += em.iterations;
        diag.objective_trace.insert(diag.objective_trace.end(), em.objective_trace.begin(),
                                    em.objective_trace.end());
        if (em.failed) return fail(em.reason + " (outer iteration " + std::to_string(outer) + ")");
        params.lobes.resize(lobe_count);
        params.lobes[l] = to_density(states[l], opt.density_form, grid.phi0);
      }
      em_time += seconds_since(t);
      if (!any_signal) {
        diag.notes.push_back("no specular signal above the diffuse level: the fit is purely diffuse");
      }

      t = Clock::now();
      for (int l = 0; l < lobe_count; ++l) {
        lobes[l].density.emplace(params.lobes[l]);
        lobes[l].shadowing.emplace(*lobes[l].density);
        lobes[l].u_lookup.emplace(lobes[l].density->u());
        lobes[l].v_lookup.emplace(lobes[l].density->v());
      }
      shadowing_time += seconds_since(t);

      t = Clock::now();
      std::vector<FresnelAccumulator> accumulators(3);
      std::vector<double> lobe_values(samples.size() * lobe_count);
      for (std::size_t i = 0; i < samples.size(); ++i) {
        const PreparedSample& s = samples[i];
        for (int l = 0; l < lobe_count; ++l) lobe_values[i * lobe_count + l] = lobes[l].lobe_factor(s);
        for (int c = 0; c < 3; ++c) {
          const double k = lobe_values[i * lobe_count + (lobe_count == 3 ? c : 0)];
          accumulators[c].add(s.value[c], k, s.schlick_term, s.weight);
        }
      }
      for (int c = 0; c < 3; ++c) {
        // rho_d stays at the robust separation's value: refitting it jointly with R_s feeds
        // back through the clamped residual (a higher rho_d removes the lobe's tail from d, the
        // narrower lobe then asks for a higher rho_d) and drifts away from the truth.
        const FresnelFit fit = fit_fresnel_and_diffuse(accumulators[c], opt.fresnel_range, false,
                                                       params.rho_d[c]);
        params.rho_d[c] = fit.rho_d;
        params.fresnel_r0[c] = fit.r_s;
      }
      // Convergence: relative RMS change of the model's predictions at the samples.
      double change = 0.0, norm = 0.0;
      for (std::size_t i = 0; i < samples.size(); ++i) {
        const PreparedSample& s = samples[i];
        double predicted = 0.0;
        for (int c = 0; c < 3; ++c) {
          const double k = lobe_values[i * lobe_count + (lobe_count == 3 ? c : 0)];
          predicted += params.rho_d[c] / kPi +
                       k * (params.fresnel_r0[c] + (1.0 - params.fresnel_r0[c]) * s.schlick_term);
        }
        change += (predicted - predictions[i]) * (predicted - predictions[i]) * s.weight;
        norm += predicted * predicted * s.weight;
        predictions[i] = predicted;
      }
      fresnel_time += seconds_since(t);
      if (!std::isfinite(change) || !std::isfinite(norm)) {
        return fail("non-finite model predictions at outer iteration " + std::to_string(outer));
      }
      if (outer > 1 && norm > 0.0 && std::sqrt(change / norm) < opt.tolerance) {
        converged = true;
        break;
      }
      if (!any_signal) {
        converged = true;
        break;
      }
    }
    for (std::size_t l = 0; l < params.lobes.size(); ++l) {
      const DensityParameters& lobe = params.lobes[l];
      if (!(lobe.rho_s > 0.0)) continue;
      // The floors of EM (see EmSettings) are active: the lobe is as narrow as the grid allows.
      if (lobe.u.spacing <= settings.min_a_spacing * (1.0 + 1e-9) ||
          lobe.v.spacing <= settings.min_b_spacing * (1.0 + 1e-9)) {
        diag.notes.push_back("lobe " + std::to_string(l) +
                             " is at the resolution limit of d (a spacing equals half the finest "
                             "cell); raise --theta-bins / --phi-bins for a sharper lobe");
      }
    }
    for (int c = 0; c < 3; ++c) {
      const double r_s = params.fresnel_r0[c];
      const bool metal = r_s >= 0.5 - 1e-12 && r_s <= 0.9 + 1e-12;
      const bool dielectric = r_s >= 0.02 - 1e-12 && r_s <= 0.2 + 1e-12;
      const bool inside = opt.fresnel_range == FresnelRange::metal        ? metal
                          : opt.fresnel_range == FresnelRange::dielectric ? dielectric
                                                                          : metal || dielectric;
      if (!inside) diag.notes.push_back(format_r_s_note(c, r_s, opt.fresnel_range));
    }
    diag.timings_seconds["binning"] = binning_time;
    diag.timings_seconds["em"] = em_time;
    diag.timings_seconds["shadowing"] = shadowing_time;
    diag.timings_seconds["fresnel"] = fresnel_time;
    diag.status = converged ? FitStatus::converged : FitStatus::iteration_cap;
    if (!converged) {
      diag.reason = "outer iteration cap (" + std::to_string(opt.max_outer_iterations) +
                    ") reached before the relative change fell below the tolerance";
    }
    report("done", diag.outer_iterations, 0, diag.objective_trace.empty() ? 0.0 : diag.objective_trace.back(), 1.0);
  } catch (const Cancelled&) {
    throw;
  } catch (const std::exception& e) {
    // Numerical trouble (e.g. a density the model classes reject) is a failed result.
    return fail(std::string("numerical failure: ") + e.what());
  }
  diag.timings_seconds["total"] = seconds_since(start);
  return result;
}

}  // namespace brdfmap
