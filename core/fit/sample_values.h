// A fitted model's values at the fit's samples, kept for the parameters they were computed for.
// Several stages compare one model with the samples: the GGX stage's weighted error of the
// model it keeps, the noise estimate, the observed quality and the log-ratio stage's current
// model (a suite table's 82,944 samples, a full evaluation of the model each). The model they
// end with is evaluated once; a stage that asks again for bit-identical parameters at the same
// directions reads the values kept (the same numbers: FittedBrdf's at the same directions).
#pragma once

#include <cstdint>
#include <vector>

#include "fit/prepared_sample.h"
#include "fit/sample_directions.h"
#include "math/conventions.h"
#include "model/model_parameters.h"

namespace brdfmap {

/// FittedBrdf(parameters)'s values at every sample's (k1, k2), in sample order; with
/// `directions` (sample_directions(samples)) g once per distinct k1 and k2 (FittedBrdf::
/// evaluate_indexed: the same numbers).
std::vector<Rgb> model_values(const FitParameters& parameters, const std::vector<PreparedSample>& samples,
                              const SampleDirections* directions = nullptr);

/// The values of the last parameters asked for.
class SampleValues {
 public:
  /// model_values(parameters, samples), computed only when `parameters` are not identical
  /// (model_parameters.h) to the last ones asked for or the samples' directions are not
  /// bit-identical to theirs; `directions` as for model_values.
  const std::vector<Rgb>& of(const FitParameters& parameters, const std::vector<PreparedSample>& samples,
                             const SampleDirections* directions = nullptr);

 private:
  bool known_ = false;
  FitParameters parameters_;
  std::size_t count_ = 0;
  std::uint64_t directions_ = 0;  ///< a hash of the samples' k1 and k2 bits
  std::vector<Rgb> values_;
};

}  // namespace brdfmap
