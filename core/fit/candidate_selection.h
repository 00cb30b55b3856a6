// The one rule by which the fitter chooses between alternatives (candidates): the preferred
// candidate (the simpler model, or the one the method favours) is kept unless the alternative's
// error is lower by more than the tolerance: preferred_error <= (1 + tolerance) alternative_error.
// Every choice of the fit goes through it: the closed-form profile against the mixture
// (kProfileTolerance), GGX against the free tail (kGgxTolerance), Schlick's rise against a
// shared and a free one (kSharedRiseTolerance), the noise-weighted refit against the
// unweighted fit (kGgxTolerance).
#pragma once

namespace brdfmap {

/// Profile `auto`: the mixture replaces the closed form only when its observed relative RMS is
/// lower by more than this fraction (two shape numbers extrapolate past the data by their family,
/// a mixture by its last components).
constexpr double kProfileTolerance = 0.10;
/// The closed form's amplitude: the rise is tied across channels unless the free rises lower the
/// weighted squared error by more than this fraction (two numbers more).
constexpr double kSharedRiseTolerance = 0.02;
/// Tail index `auto`: the closed form's lobe becomes GGX (nu = 1, ggx_refinement.h) unless its
/// weighted squared error is more than this fraction above the free tail's: GGX is one number
/// fewer and the family renderers take, so it is kept whenever the samples do not tell the two
/// apart. The noise-weighted refit is kept by the same margin.
constexpr double kGgxTolerance = 0.02;

/// True when the preferred candidate is kept: its error is at most (1 + tolerance) times the
/// alternative's.
inline bool keeps_preferred(double preferred_error, double alternative_error, double tolerance) {
  return preferred_error <= (1.0 + tolerance) * alternative_error;
}

}  // namespace brdfmap
