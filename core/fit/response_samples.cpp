// The samples as an instrument of a given response reads them (response_samples.h).
#include "fit/response_samples.h"

#include <algorithm>
#include <cmath>

#include "model/fitted_brdf.h"

namespace brdfmap {

namespace {

/// Whether the response may change `reference`'s value at `s` by more than the tolerance: near
/// the mirror direction (within the spot's reach plus two lobe widths) always; elsewhere when
/// the Laplacian of the specular part, probed 1.5 sigma away along both axes, predicts a change
/// above a tenth of the tolerance (the Gaussian's second-order effect, sigma^2 / 2 times it).
bool may_spread(const FittedBrdf& reference, const PreparedSample& s, double sigma, const LobeWidths& widths,
                double epsilon) {
  const double mx = -s.k1.x - s.k2.x, my = -s.k1.y - s.k2.y;
  const double near = 3.5 * sigma + 2.0 * std::max(widths.along, widths.across);
  if (mx * mx + my * my < near * near) return true;
  const DiskAxis axis = incidence_axis(s.k1, s.k2);
  const double ax = axis.x, ay = axis.y;
  const double h = 1.5 * sigma;
  const Rgb center = reference.specular(s.k1, s.k2);
  Rgb sum{0.0, 0.0, 0.0};
  const double offsets[4][2] = {{h, 0.0}, {-h, 0.0}, {0.0, h}, {0.0, -h}};
  for (const auto& o : offsets) {
    const double x = s.k2.x + o[0] * ax - o[1] * ay, y = s.k2.y + o[0] * ay + o[1] * ax;
    const double r2 = x * x + y * y;
    if (r2 >= 1.0 - 1e-6) return true;  // at the rim: let the rule decide
    const Rgb f = reference.specular(s.k1, Vec3{x, y, std::sqrt(1.0 - r2)});
    for (int c = 0; c < 3; ++c) sum[c] += f[c] - center[c];
  }
  const Rgb value = reference.evaluate(s.k1, s.k2).value_or(center);
  for (int c = 0; c < 3; ++c) {
    const double change = sigma * sigma / 2.0 * sum[c] / (h * h);
    if (std::abs(change) > 0.1 * kResponseTolerance * (std::max(value[c], 0.0) + epsilon)) return true;
  }
  return false;
}

}  // namespace

ResponseSamples response_samples(const std::vector<PreparedSample>& samples, const MeasuredResponse& response,
                                 const FittedBrdf& reference, double epsilon, const std::vector<std::size_t>* rows) {
  std::vector<char> listed;
  if (rows != nullptr) {
    listed.assign(samples.size(), 0);
    for (std::size_t j : *rows) listed[j] = 1;
  }
  ResponseSamples out;
  out.response = response;
  out.first.reserve(samples.size() + 1);
  double alpha = 1.0;
  for (const DensityParameters& lobe : reference.parameters().lobes) alpha = std::min({alpha, lobe.alpha_x, lobe.alpha_y});
  std::vector<ResponseNode> nodes;
  std::vector<PreparedSample> candidates;
  for (std::size_t j = 0; j < samples.size(); ++j) {
    const PreparedSample& s = samples[j];
    out.first.push_back(out.nodes.size());
    const LobeWidths widths = lobe_widths(alpha, s.k1, s.k2, response.chart);
    if (!response.identity() && (listed.empty() || listed[j] != 0) && may_spread(reference, s, response.disk_sigma, widths, epsilon)) {
      response_nodes(response, s.k1, s.k2, widths, nodes);
      const Vec3 s1 = to_sample_frame(response, s.k1), s2 = to_sample_frame(response, s.k2);
      const Rgb nominal = reference.specular(s1, s2);
      const Rgb value = reference.evaluate(s1, s2).value_or(nominal);
      Rgb spread{0.0, 0.0, 0.0};
      candidates.clear();
      for (const ResponseNode& n : nodes) {
        PreparedSample node = s;
        node.k1 = to_sample_frame(response, s.k1);
        node.k2 = to_sample_frame(response, n.k2);
        node.h = half_vector(node.k1, node.k2);
        node.cos_d = std::clamp(node.k1.dot(node.h), 0.0, 1.0);
        const Rgb f = reference.specular(node.k1, node.k2);
        for (int c = 0; c < 3; ++c) spread[c] += n.weight * f[c];
        candidates.push_back(node);
      }
      bool changes = false;
      for (int c = 0; c < 3; ++c) {
        changes = changes || std::abs(spread[c] - nominal[c]) > kResponseTolerance * (std::max(value[c], 0.0) + epsilon);
      }
      if (changes && nodes.size() > 1) {
        for (std::size_t q = 0; q < nodes.size(); ++q) {
          out.nodes.push_back(candidates[q]);
          out.weight.push_back(nodes[q].weight);
        }
        continue;
      }
    }
    out.nodes.push_back(s);
    out.weight.push_back(1.0);
  }
  out.first.push_back(out.nodes.size());
  return out;
}

std::vector<PreparedSample> corrected_samples(const std::vector<PreparedSample>& samples,
                                              const MeasuredResponse& response) {
  std::vector<PreparedSample> out = samples;
  if (!response.distorted()) return out;
  for (PreparedSample& s : out) {
    s.k2 = to_true_direction(response, s.k2);
    s.h = half_vector(s.k1, s.k2);
    s.cos_d = s.k1.dot(s.h);
    s.theta_o = std::acos(std::clamp(s.k2.z, -1.0, 1.0));
    s.phi_o = wrap_angle(std::atan2(s.k2.y, s.k2.x));
  }
  return out;
}

std::vector<PreparedSample> turned_samples(const std::vector<PreparedSample>& samples, const MeasuredResponse& response) {
  std::vector<PreparedSample> out = samples;
  if (!response.tilted()) return out;
  for (PreparedSample& s : out) {
    s.k1 = to_sample_frame(response, s.k1);
    s.k2 = to_sample_frame(response, s.k2);
    s.h = to_sample_frame(response, s.h);
  }
  return out;
}

Rgb response_specular(const FittedBrdf& model, const std::vector<PreparedSample>& samples,
                      const ResponseSamples* response, std::size_t j) {
  if (response == nullptr || !response->spread(j)) return model.specular(samples[j].k1, samples[j].k2);
  Rgb out{0.0, 0.0, 0.0};
  for (std::size_t q = response->first[j]; q < response->first[j + 1]; ++q) {
    const Rgb f = model.specular(response->nodes[q].k1, response->nodes[q].k2);
    for (int c = 0; c < 3; ++c) out[c] += response->weight[q] * f[c];
  }
  return out;
}

Rgb response_value(const FittedBrdf& model, const std::vector<PreparedSample>& samples,
                   const ResponseSamples* response, std::size_t j) {
  const PreparedSample& s = samples[j];
  const Rgb f = model.evaluate(s.k1, s.k2).value_or(Rgb{0.0, 0.0, 0.0});
  if (response == nullptr || !response->spread(j)) return f;
  const Rgb nominal = model.specular(s.k1, s.k2);
  const Rgb spread = response_specular(model, samples, response, j);
  Rgb out{};
  for (int c = 0; c < 3; ++c) out[c] = std::max(f[c] - nominal[c] + spread[c], 0.0);
  return out;
}

}  // namespace brdfmap
