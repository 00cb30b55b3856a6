// The samples as an instrument of a given response reads them (model/measured_response.h), for
// the log-ratio fits (log_ratio_fit.h, log_ratio_profile.h): per sample the nodes of the
// response around its outgoing direction, each a PreparedSample with k2, h and k1.h of the
// node. A sample whose lobe the response does not change -- the body and the far tail, where
// the lobe is flat over a spot -- keeps one node, itself, so the fits pay for the response only
// near the peak.
#pragma once

#include <cstddef>
#include <vector>

#include "fit/prepared_sample.h"
#include "model/measured_response.h"

namespace brdfmap {

class FittedBrdf;

struct ResponseSamples {
  MeasuredResponse response;
  /// Sample j's nodes are nodes[first[j]] ... nodes[first[j + 1] - 1]; first has
  /// samples.size() + 1 entries.
  std::vector<std::size_t> first;
  std::vector<PreparedSample> nodes;
  std::vector<double> weight;

  std::size_t node_count(std::size_t j) const { return first[j + 1] - first[j]; }
  /// Sample j is read through more than one node.
  bool spread(std::size_t j) const { return node_count(j) > 1; }
};

/// A sample keeps one node when averaging `reference`'s specular part over its nodes changes
/// the reference's value there by less than this fraction of it (plus the log ratio's offset):
/// a change the log ratio cannot see.
inline constexpr double kResponseTolerance = 2e-3;

/// The samples read through `response`, judged spread or not by `reference` (a model near the
/// one being fitted: the stage's GGX candidate), with `epsilon` the log ratio's offset. Only the
/// samples listed in `rows` (every sample when null) may be spread; the others keep one node.
/// `samples` are in the instrument's frame: the nodes are placed in its disk and, when the
/// response is tilted, turned into the sample's frame (a spread sample's nodes then go with
/// turned_samples' copy of it).
ResponseSamples response_samples(const std::vector<PreparedSample>& samples, const MeasuredResponse& response,
                                 const FittedBrdf& reference, double epsilon,
                                 const std::vector<std::size_t>* rows = nullptr);

/// `samples` with each recorded outgoing direction taken to the one whose light the detector
/// point receives (model/measured_response.h to_true_direction; k2, h, k1.h, theta_o and phi_o
/// follow): the samples in the instrument's frame as the lens of `response` sees them. A copy
/// of them when it has no distortion.
std::vector<PreparedSample> corrected_samples(const std::vector<PreparedSample>& samples,
                                              const MeasuredResponse& response);

/// `samples` turned into the sample's frame of `response` (model/measured_response.h
/// to_sample_frame: k1, k2 and h; k1.h is unchanged). A copy of them when it is not tilted.
std::vector<PreparedSample> turned_samples(const std::vector<PreparedSample>& samples, const MeasuredResponse& response);

/// Sample j's specular part of `model` as the response reads it (the nodes' weighted mean), or
/// the nominal value when `response` is null or the sample is not spread.
Rgb response_specular(const FittedBrdf& model, const std::vector<PreparedSample>& samples,
                      const ResponseSamples* response, std::size_t j);

/// Sample j's value of `model` as the response reads it (AsMeasuredBrdf's value at the sample).
Rgb response_value(const FittedBrdf& model, const std::vector<PreparedSample>& samples,
                   const ResponseSamples* response, std::size_t j);

}  // namespace brdfmap
