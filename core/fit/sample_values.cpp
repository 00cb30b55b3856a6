// A fitted model's values at the fit's samples (sample_values.h).
#include "fit/sample_values.h"

#include <cstring>

#include "model/fitted_brdf.h"

namespace brdfmap {

namespace {

/// A hash of every sample's k1 and k2, bit for bit (the directions the values are taken at):
/// each component mixed with its position, the products summed (no chain through a multiply,
/// a fraction of a millisecond for a UTIA table).
std::uint64_t directions_hash(const std::vector<PreparedSample>& samples) {
  std::uint64_t h = 0;
  std::uint64_t position = 0;
  for (const PreparedSample& s : samples) {
    const double d[6] = {s.k1.x, s.k1.y, s.k1.z, s.k2.x, s.k2.y, s.k2.z};
    for (double v : d) {
      std::uint64_t bits = 0;
      std::memcpy(&bits, &v, sizeof bits);
      h += (bits ^ (++position * 0x9e3779b97f4a7c15ull)) * 0xff51afd7ed558ccdull;
    }
  }
  return h;
}

}  // namespace

std::vector<Rgb> model_values(const FitParameters& parameters, const std::vector<PreparedSample>& samples,
                              const SampleDirections* directions) {
  const FittedBrdf brdf(parameters);
  std::vector<Rgb> out(samples.size());
  if (directions != nullptr && directions->k1.of_sample.size() == samples.size() &&
      directions->k2.of_sample.size() == samples.size()) {
    brdf.evaluate_indexed(directions->k1.directions, directions->k1.of_sample, directions->k2.directions,
                          directions->k2.of_sample, out.data());
    return out;
  }
  for (std::size_t i = 0; i < samples.size(); ++i) out[i] = *brdf.evaluate(samples[i].k1, samples[i].k2);
  return out;
}

const std::vector<Rgb>& SampleValues::of(const FitParameters& parameters, const std::vector<PreparedSample>& samples,
                                         const SampleDirections* directions) {
  const std::uint64_t hash = directions_hash(samples);
  if (!known_ || count_ != samples.size() || directions_ != hash || !identical(parameters, parameters_)) {
    values_ = model_values(parameters, samples, directions);
    parameters_ = parameters;
    count_ = samples.size();
    directions_ = hash;
    known_ = true;
  }
  return values_;
}

}  // namespace brdfmap
