// Estimation of the noise model var = sigma_a^2 + sigma_r^2 f^2 from a fit's residuals.
#include "fit/noise_model.h"

#include <algorithm>
#include <cmath>
#include <optional>

#include "table/brdf_function.h"

namespace brdfmap {

namespace {

// Reweighted passes of the variance regression after the first, unweighted one.
constexpr int kVarianceRefinements = 2;

struct Variance {
  double additive = 0.0;  ///< A = sigma_a^2
  double relative = 0.0;  ///< R = sigma_r^2
};

/// Weighted least squares of r2 = A + R f2 with A, R >= 0 (a boundary solution when the free
/// one has a negative term).
Variance fit_variance(const std::vector<double>& f2, const std::vector<double>& r2, const std::vector<double>& u) {
  double n = 0.0, sf = 0.0, sff = 0.0, sr = 0.0, srf = 0.0;
  for (std::size_t i = 0; i < f2.size(); ++i) {
    if (f2[i] < 0.0) continue;
    n += u[i];
    sf += u[i] * f2[i];
    sff += u[i] * f2[i] * f2[i];
    sr += u[i] * r2[i];
    srf += u[i] * r2[i] * f2[i];
  }
  Variance v;
  const double det = n * sff - sf * sf;
  if (det > 0.0) {
    v.additive = (sr * sff - srf * sf) / det;
    v.relative = (n * srf - sf * sr) / det;
    if (v.additive >= 0.0 && v.relative >= 0.0) return v;
  }
  // R = 0 gives A = sr / n, A = 0 gives R = srf / sff; the weighted squared misfit of each,
  // less the common sum u r2^2, is -A sr and -R srf. Keep the smaller.
  const double a_only = n > 0.0 ? sr / n : 0.0;
  const double r_only = sff > 0.0 ? srf / sff : 0.0;
  if (-r_only * srf < -a_only * sr) return {0.0, r_only};
  return {a_only, 0.0};
}

/// The estimate from the model's value at each sample, `value_at(i)` (std::nullopt: the model
/// has none there).
template <typename ValueAt>
NoiseEstimate estimate_from(const std::vector<PreparedSample>& samples, ValueAt&& value_at) {
  NoiseEstimate out;
  // Per sample, the means over the channels of f^2 and of the squared residual; f2 = -1: not
  // compared.
  std::vector<double> f2(samples.size(), -1.0), r2(samples.size(), 0.0);
  double count = 0.0, residuals = 0.0, values = 0.0;
  for (std::size_t i = 0; i < samples.size(); ++i) {
    const PreparedSample& s = samples[i];
    const std::optional<Rgb> f = value_at(i);
    if (!f) continue;
    double m2 = 0.0, e2 = 0.0, v2 = 0.0;
    for (int c = 0; c < 3; ++c) {
      m2 += (*f)[c] * (*f)[c] / 3.0;
      e2 += ((*f)[c] - s.value[c]) * ((*f)[c] - s.value[c]) / 3.0;
      v2 += s.value[c] * s.value[c] / 3.0;
    }
    if (!std::isfinite(m2) || !std::isfinite(e2) || !std::isfinite(v2)) continue;
    f2[i] = m2;
    r2[i] = e2;
    count += 1.0;
    residuals += e2;
    values += v2;
  }
  if (!(count > 1.0) || !(values > 0.0) || !(residuals > kNoiseResidualFloor * kNoiseResidualFloor * values)) {
    return out;
  }
  // A squared residual scatters about its variance by about the variance itself, so after the
  // first pass every sample is weighted by 1 / variance^2 (iteratively reweighted least squares):
  // the bright samples would otherwise decide sigma_a too.
  auto mean_variance_of = [&](const Variance& v) {
    double mean = 0.0;
    for (std::size_t i = 0; i < samples.size(); ++i) {
      if (f2[i] >= 0.0) mean += (v.additive + v.relative * f2[i]) / count;
    }
    return mean;
  };
  std::vector<double> u(samples.size(), 1.0);
  Variance v = fit_variance(f2, r2, u);
  for (int pass = 0; pass < kVarianceRefinements; ++pass) {
    const double mean_variance = mean_variance_of(v);
    if (!(mean_variance > 0.0)) break;
    const double floor = kNoiseVarianceFloor * mean_variance;
    for (std::size_t i = 0; i < samples.size(); ++i) {
      const double variance = std::max(v.additive + v.relative * std::max(f2[i], 0.0), floor);
      u[i] = 1.0 / (variance * variance);
    }
    v = fit_variance(f2, r2, u);
  }
  const double mean_variance = mean_variance_of(v);
  if (!(mean_variance > 0.0) || !std::isfinite(mean_variance)) return out;
  out.noise.additive_sigma = std::sqrt(v.additive);
  out.noise.relative_sigma = std::sqrt(v.relative);
  out.noise.valid = true;
  out.weights.resize(samples.size());
  const double floor = kNoiseVarianceFloor * mean_variance;
  for (std::size_t i = 0; i < samples.size(); ++i) {
    // A sample the model could not be evaluated at keeps the mean variance.
    const double variance = f2[i] < 0.0 ? mean_variance : std::max(v.additive + v.relative * f2[i], floor);
    out.weights[i] = samples[i].weight * mean_variance / variance;
  }
  return out;
}

}  // namespace

NoiseEstimate estimate_noise(const std::vector<PreparedSample>& samples, const BrdfFunction& model) {
  return estimate_from(samples, [&](std::size_t i) { return model.evaluate(samples[i].k1, samples[i].k2); });
}

NoiseEstimate estimate_noise(const std::vector<PreparedSample>& samples, const std::vector<Rgb>& model_values) {
  return estimate_from(samples, [&](std::size_t i) { return std::optional<Rgb>(model_values[i]); });
}

}  // namespace brdfmap
