// Value types of a finished fit: every parameter, the options used and diagnostics.
#pragma once

#include <map>
#include <string>
#include <vector>

#include "fit/fit_options.h"
#include "fit/fit_quality.h"
#include "math/conventions.h"

namespace brdfmap {

/// A constrained Gaussian mixture (docs/method.md eq. 7-10): component k (1-based) has mean
/// offset + spacing * k and standard deviation spacing; weights are >= 0 and sum to 1.
/// period > 0 makes the components wrapped (periodic) with that period; 0 = not periodic.
struct MixtureParameters {
  std::vector<double> weights;
  double offset = 0.0;   ///< Gamma (for u) or Lambda (for v), radians or slope units
  double spacing = 0.1;  ///< tau (for u) or sigma (for v)
  double period = 0.0;
};

/// One microfacet density p(h).
///  separable:   p = rho_s * u(theta_h) * v(phi_h)                         (the paper, eq. 5)
///  slope_space: p = rho_s * u(x) * v(y) / cos^3 theta_h, with x = tan theta_h cos(phi_h - phi0),
///               y = tan theta_h sin(phi_h - phi0)
///  projected_disk: p = rho_s * u(x) * v(y), x = sin theta_h cos(phi_h - phi0),
///               y = sin theta_h sin(phi_h - phi0)
///  elliptical: p = rho_s * u(zeta) / (pi alpha_x alpha_y (1 + s)^(3/2) cos^4 theta_h), with
///               s = (x / alpha_x)^2 + (y / alpha_y)^2 over the rotated slopes x, y and
///               zeta = sqrt(1 - (1 + s)^(-1/2)); u is the mixture `u` (profile mixture) or
///               (1 + s)^(3/2) (1 + beta s / nu)^-(nu + 1) (profile student_t, `u` unused);
///               v is unused (one flat component, kept for a uniform layout).
struct DensityParameters {
  DensityForm form = DensityForm::separable;
  double rho_s = 1.0;
  MixtureParameters u;
  MixtureParameters v;
  double phi0 = 0.0;  ///< slope/disk/elliptical rotation (radians); unused for the separable form
  double alpha_x = 1.0;  ///< elliptical: slope scale along the rotated x axis
  double alpha_y = 1.0;  ///< elliptical: slope scale along the rotated y axis
  ProfileShape profile = ProfileShape::mixture;  ///< elliptical: the form of u
  double profile_beta = 1.0;  ///< elliptical student_t: scale of s (> 0)
  double profile_nu = 1.0;    ///< elliptical student_t: tail index (> 0; 1 = GGX)
};

/// The fitted BRDF: f_r = rho_d / pi + rho(k1, k2) per channel (docs/method.md eq. 1).
struct FitParameters {
  Rgb rho_d{0.0, 0.0, 0.0};       ///< diffuse albedo per channel
  /// Specular amplitude per channel: F_c(c) = fresnel_r0[c] + fresnel_rise[c] (1 - c)^5,
  /// c = k1.h. Schlick's form (eq. 3) is fresnel_rise = 1 - fresnel_r0; a fitted amplitude has
  /// both free (>= 0), since p is scale invariant and F is then the only magnitude knob.
  Rgb fresnel_r0{0.04, 0.04, 0.04};
  Rgb fresnel_rise{0.96, 0.96, 0.96};
  /// F_c(cos_d), cos_d = k1.h (clamped to [0, 1]).
  double amplitude(int channel, double cos_d) const;
  /// Sets Schlick's form with R_s = r0 per channel.
  void set_schlick(const Rgb& r0) {
    fresnel_r0 = r0;
    for (int c = 0; c < 3; ++c) fresnel_rise[c] = 1.0 - r0[c];
  }
  /// One density shared by all channels, or three (one per channel) when fitted per channel.
  std::vector<DensityParameters> lobes;
};

enum class FitStatus { converged, iteration_cap, failed };
const char* to_string(FitStatus status);

struct FitDiagnostics {
  FitStatus status = FitStatus::failed;
  std::string reason;                  ///< why it failed or stopped; empty when converged
  int outer_iterations = 0;
  int inner_iterations = 0;            ///< total over all outer iterations
  std::vector<double> objective_trace; ///< MAP objective (eq. 20) after each inner iteration
  std::map<std::string, double> timings_seconds;  ///< per stage: "diffuse", "binning", "em", ...
  std::vector<std::string> notes;      ///< e.g. "R_s of channel r left the metal range"
  std::size_t observed_samples = 0;
  std::size_t missing_samples = 0;
  /// Whether the fitted density is rotation invariant about the normal, and why.
  bool isotropic = false;
  std::string isotropy_reason;
  /// Which profile the elliptical form kept, and why (empty for the other forms).
  std::string profile_reason;
  /// How the amplitude's rise was fitted: per channel, or tied across channels (closed-form
  /// profile), and why.
  std::string amplitude_reason;
  /// True when some channel's amplitude lets F exceed 1 by more than 5 % (a_c or a_c + b_c above
  /// 1.05; a Schlick lobe refitted from noisy data lands within a few percent of 1): the lobe
  /// reflects more than a perfect mirror's microfacets would (a scaled table, or a lobe shape
  /// the density cannot represent). Always false with AmplitudeMode::bounded.
  bool amplitude_exceeds_bound = false;
  /// How well the fitted BRDF reproduces the observed samples (fit_quality.h).
  FitQuality quality;
};

struct FitResult {
  FitParameters parameters;
  FitOptions options;  ///< the options actually used (preset values resolved)
  FitDiagnostics diagnostics;
};

}  // namespace brdfmap
