// Support for the numerical hard cases (issue 7): run fit_brdf while recording every inner EM
// iteration, and check what every hard case must satisfy whatever its outcome.
//
// Objective trace semantics (core/fit/fitter.cpp, em_fitter.h): the MAP objective eq. 20 is
// defined for a fixed observed distribution d, and d is re-binned in every outer iteration
// (new R_s, rho_d and shadowing). So the objective is monotone only within one inner EM run.
// The progress callback reports ("em", outer, inner, objective) after every inner iteration,
// with `inner` restarting at 1 for each run: that splits the trace into runs.
#pragma once

#include <catch2/catch.hpp>

#include <cmath>
#include <random>
#include <string>
#include <vector>

#include "fit/fitter.h"
#include "math/conventions.h"
#include "model/fitted_brdf.h"
#include "synth/sample_table.h"

namespace brdfmap::hard {

/// One inner EM run: the objective after each of its iterations.
struct InnerRun {
  int outer = 0;
  std::vector<double> objective;
};

/// A fit and the inner runs the progress callback saw.
struct RecordedFit {
  FitResult result;
  std::vector<InnerRun> runs;
};

inline RecordedFit run_fit(const BrdfTable& table, const FitOptions& options) {
  RecordedFit out;
  int last_inner = 0, last_outer = -1;
  out.result = fit_brdf(table, options, [&](const FitProgress& p) {
    if (p.stage != "em") return true;
    if (p.outer_iteration != last_outer || p.inner_iteration <= last_inner) {
      out.runs.push_back(InnerRun{p.outer_iteration, {}});
    }
    out.runs.back().objective.push_back(p.objective);
    last_outer = p.outer_iteration;
    last_inner = p.inner_iteration;
    return true;
  });
  return out;
}

/// Draft-quality options (seconds per fit), with overrides.
inline FitOptions draft_options() {
  FitOptions o;
  o.quality = Quality::draft;
  return o;
}

/// Every number a fit returns is finite; mixture weights are a distribution; spacings > 0.
inline void require_finite_parameters(const FitResult& r) {
  const FitParameters& p = r.parameters;
  for (int c = 0; c < 3; ++c) {
    INFO("channel " << c);
    REQUIRE(std::isfinite(p.rho_d[c]));
    REQUIRE(p.rho_d[c] >= 0.0);
    REQUIRE(std::isfinite(p.fresnel_r0[c]));
  }
  for (const DensityParameters& lobe : p.lobes) {
    REQUIRE(std::isfinite(lobe.rho_s));
    REQUIRE(lobe.rho_s >= 0.0);
    REQUIRE(std::isfinite(lobe.phi0));
    for (const MixtureParameters* m : {&lobe.u, &lobe.v}) {
      REQUIRE(std::isfinite(m->offset));
      REQUIRE(std::isfinite(m->spacing));
      REQUIRE(m->spacing > 0.0);
      double sum = 0.0;
      for (double w : m->weights) {
        REQUIRE(std::isfinite(w));
        REQUIRE(w >= 0.0);
        sum += w;
      }
      if (lobe.rho_s > 0.0) REQUIRE(std::fabs(sum - 1.0) < 1e-6);
    }
  }
}

/// The objective is finite and never falls within an inner run (relative slack 1e-9 for
/// rounding). Returns the number of runs checked.
inline int require_monotone_inner_runs(const RecordedFit& fit) {
  for (double v : fit.result.diagnostics.objective_trace) REQUIRE(std::isfinite(v));
  for (const InnerRun& run : fit.runs) {
    for (std::size_t i = 1; i < run.objective.size(); ++i) {
      INFO("outer " << run.outer << ", inner " << i + 1 << ": " << run.objective[i - 1] << " -> "
                    << run.objective[i]);
      REQUIRE(std::isfinite(run.objective[i]));
      REQUIRE(run.objective[i] >= run.objective[i - 1] - 1e-9 * std::max(1.0, std::fabs(run.objective[i - 1])));
    }
  }
  return static_cast<int>(fit.runs.size());
}

/// Directions including grazing ones (up to 89.9 deg) and the poles.
inline std::vector<DirectionPair> probe_directions() {
  std::vector<DirectionPair> pairs;
  const double thetas[] = {0.0, 10.0, 30.0, 45.0, 60.0, 75.0, 85.0, 89.0, 89.9};
  for (double ti : thetas) {
    for (double to : thetas) {
      for (double dphi : {0.0, 90.0, 180.0, 270.0, 359.9}) {
        pairs.push_back({degrees_to_radians(ti), degrees_to_radians(37.0),
                         degrees_to_radians(to), degrees_to_radians(std::fmod(37.0 + dphi, 360.0))});
      }
    }
  }
  return pairs;
}

/// The fitted model evaluates to finite, non-negative values everywhere (grazing included).
inline void require_finite_model(const FitResult& r) {
  const FittedBrdf model(r.parameters);
  for (const DirectionPair& d : probe_directions()) {
    const auto value = model.evaluate(direction_from_spherical(d.theta_i, d.phi_i),
                                      direction_from_spherical(d.theta_o, d.phi_o));
    REQUIRE(value.has_value());
    for (int c = 0; c < 3; ++c) {
      INFO("theta_i " << d.theta_i << " theta_o " << d.theta_o << " channel " << c);
      REQUIRE(std::isfinite((*value)[c]));
      REQUIRE((*value)[c] >= 0.0);
    }
  }
}

/// What every hard case requires of a fit that did not fail: finite parameters, a finite
/// model, a monotone objective in every inner run.
inline void require_sane_success(const RecordedFit& fit) {
  const FitDiagnostics& d = fit.result.diagnostics;
  INFO("status " << to_string(d.status) << ": " << d.reason);
  REQUIRE(d.status != FitStatus::failed);
  require_finite_parameters(fit.result);
  require_finite_model(fit.result);
  require_monotone_inner_runs(fit);
}

/// A failure must say why.
inline void require_clear_failure(const FitResult& r) {
  REQUIRE(r.diagnostics.status == FitStatus::failed);
  REQUIRE(!r.diagnostics.reason.empty());
}

/// Relative RMS of cosine-weighted values (docs/method.md section 5) between the fit and a truth on
/// `pairs`, over all channels.
inline double relative_rms(const FitResult& r, const BrdfFunction& truth,
                           const std::vector<DirectionPair>& pairs) {
  const FittedBrdf model(r.parameters);
  double num = 0.0, den = 0.0;
  for (const DirectionPair& d : pairs) {
    const Vec3 k1 = direction_from_spherical(d.theta_i, d.phi_i);
    const Vec3 k2 = direction_from_spherical(d.theta_o, d.phi_o);
    const auto f = truth.evaluate(k1, k2);
    const auto g = model.evaluate(k1, k2);
    if (!f || !g) continue;
    const double w = std::cos(d.theta_i) * std::cos(d.theta_i);
    for (int c = 0; c < 3; ++c) {
      num += ((*g)[c] - (*f)[c]) * ((*g)[c] - (*f)[c]) * w;
      den += (*f)[c] * (*f)[c] * w;
    }
  }
  return den > 0.0 ? std::sqrt(num / den) : 0.0;
}

/// Direction pairs off the table nodes with max(theta_i, theta_o) <= max_deg.
inline std::vector<DirectionPair> evaluation_pairs(double max_deg) {
  std::vector<DirectionPair> pairs;
  for (double ti = 3.0; ti <= max_deg; ti += 6.0) {
    for (double to = 3.0; to <= max_deg; to += 6.0) {
      for (double pi_ = 7.5; pi_ < 360.0; pi_ += 45.0) {
        for (double po = 7.5; po < 360.0; po += 15.0) {
          pairs.push_back({degrees_to_radians(ti), degrees_to_radians(pi_), degrees_to_radians(to),
                           degrees_to_radians(po)});
        }
      }
    }
  }
  return pairs;
}

/// The test tables' grid: theta 0..80 deg step 10, phi step 15 (46,656 pairs).
inline SynthGrid test_grid() { return SynthGrid::regular(10.0, 80.0, 15.0); }

}  // namespace brdfmap::hard
