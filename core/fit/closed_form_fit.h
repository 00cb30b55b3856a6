// The closed-form (Student-t) profile of the elliptical density fitted in value space: with the
// shadowing normalisers g of the current outer iteration held fixed, every observed value is
//   f_c = rho_d,c / pi + (a_c + b_c q) t(beta s; nu) E,   E = <h.n> / (4 g(k1) g(k2) cos^4 theta_h),
// with q = (1 - k1.h)^n (n = 5, Schlick's rise, or 1: model/model_parameters.h), s the elliptical radius on the lobe's axes and t the Student-t slope
// distribution (model/microfacet_density.h). For given shape numbers (beta, nu, and the axes'
// log ratio change kappa) the rest is linear: (rho_d, a, b) per channel by constrained least
// squares (fresnel_fit.h, fit_amplitude_and_diffuse). The shape numbers are searched over the
// weighted squared error (cos^2 theta_i weights: the accuracy metric's), so the lobe's core,
// tail, amplitude and diffuse floor are fitted together -- not alternated, which converges
// slowly when the diffuse floor and the tail trade against each other. With two candidate
// exponents the whole search runs for each, and the second is taken only when its error is
// clearly lower (kLinearRiseTolerance): each exponent is compared at its own best shape.
//
// Speed: samples are grouped in fine bins of the elliptical coordinate, inside which t is taken
// constant, so each trial of (beta, nu) costs O(bins), not O(samples).
#pragma once

#include <vector>

#include "math/conventions.h"
#include "math/equal_directions.h"

namespace brdfmap {

struct ClosedFormSample {
  Vec3 h;                     ///< unit half vector, h.z > 0
  double weight = 0.0;        ///< cos^2 theta_i
  double lobe_scale = 0.0;    ///< E above
  double cos_d = 1.0;         ///< k1.h (the rise term is (1 - cos_d)^n)
  Rgb value{};
};

struct ClosedFormSettings {
  double phi0 = 0.0;     ///< the lobe's axes (lobe_axes.h)
  double alpha_x = 1.0;
  double alpha_y = 1.0;
  bool refine_ratio = false;  ///< search kappa (else kappa = start_kappa)
  /// Searched range of kappa: start_kappa -+ ratio_bracket, within -+kMaxAxisRatioChange.
  double ratio_bracket = 0.3;
  /// Search the axes' angle too: phi0 + angle, angle in start_angle -+ angle_bracket (radians).
  bool refine_angle = false;
  double start_angle = 0.0;
  double angle_bracket = 0.02;
  bool bounded = false;       ///< F <= 1 (AmplitudeMode::bounded)
  /// Candidate rise exponents n, the preferred first (at most kMaxRiseCandidates).
  std::vector<double> rise_exponents = {5.0};
  std::vector<int> channels = {0, 1, 2};  ///< channels this lobe carries
  Rgb rho_d_max{1.0, 1.0, 1.0};
  double start_beta = 1.0, start_nu = 1.0, start_kappa = 0.0;
  bool start_valid = false;   ///< start from (start_beta, start_nu): refinement only
  /// The exponent the start's shape was fitted with: only that candidate starts from it, the
  /// others search from scratch.
  double start_rise_exponent = 5.0;
};

struct ClosedFormFit {
  double beta = 1.0;
  double nu = 1.0;
  /// The axes become alpha_x e^(kappa / 2), alpha_y e^(-kappa / 2) (their product unchanged).
  double kappa = 0.0;
  /// The axes turned to phi0 + angle (0 unless refine_angle).
  double angle = 0.0;
  Rgb rho_d{0.0, 0.0, 0.0};
  double rise_exponent = 5.0;  ///< the candidate taken at the final shape
  double error = 0.0;  ///< weighted squared error over the weighted sum of values^2
  bool valid = false;
};

constexpr int kMaxRiseCandidates = 2;
/// A candidate rise exponent after the first is taken only when its weighted squared error is
/// below (1 - kLinearRiseTolerance) times the first's: on noisy samples that do not tell the
/// two apart (a noisy GGX measured to 75 degrees: 0.0209 against 0.0209 relative RMS) the
/// physical Fresnel rise stays; a Ward-like lobe measured the same way is 15 % lower with n = 1.
constexpr double kLinearRiseTolerance = 0.05;

/// Bound of |kappa|: the axis ratio is refined by at most e^0.3 (35 %) either way.
constexpr double kMaxAxisRatioChange = 0.3;

/// The fit. `groups`, when given, is group_half_vectors(samples) (closed_form_binning.h): a
/// caller fitting the same samples every outer iteration groups them once.
ClosedFormFit fit_closed_form(const std::vector<ClosedFormSample>& samples, const ClosedFormSettings& settings,
                              const DirectionGroups* groups = nullptr);

}  // namespace brdfmap
