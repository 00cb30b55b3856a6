// The instrument's response and the material as it reads it (measured_response.h).
#include "model/measured_response.h"

#include <algorithm>
#include <array>
#include <cctype>
#include <cmath>

#include "math/errors.h"
#include "model/fitted_brdf.h"

namespace brdfmap {

namespace {

// A node this close to the disk's rim is at the horizon: cos theta below 1e-3.
constexpr double kRimRadiusSquared = 1.0 - 1e-6;
// The rule spans +-kReach sigma (the Gaussian's mass beyond it, 0.05 % per axis, is left out
// and the rest renormalised).
constexpr double kReach = 3.5;
// Widths below this are floored (a lobe that narrow is a mirror for any instrument).
constexpr double kMinWidth = 1e-4;

/// An odd node count along one axis for a lobe of `width` under a spot of `sigma`.
int nodes_along(double sigma, double width) {
  const double span = 2.0 * kReach * sigma;
  const int n = static_cast<int>(std::ceil(span / (kNodeSpacing * std::max(width, kMinWidth))));
  const int odd = n % 2 == 0 ? n + 1 : n;
  return std::clamp(odd, 5, kMaxNodesPerAxis);
}

}  // namespace

std::optional<SpotChart> instrument_spot_chart(const std::string& system_name) {
  std::string name = system_name;
  for (char& c : name) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  if (name.find("mini-diff") != std::string::npos || name.find("minidiff") != std::string::npos) return SpotChart::disk;
  if (name.find("gonio") != std::string::npos) return SpotChart::sphere;
  return std::nullopt;
}

double instrument_lens_distortion(const std::string& system_name) {
  return instrument_spot_chart(system_name) == SpotChart::disk ? kMiniDiffDistortion : 0.0;
}

Vec3 MeasuredResponse::normal() const {
  return Vec3{tilt_x, tilt_y, std::sqrt(std::max(1.0 - tilt_x * tilt_x - tilt_y * tilt_y, 0.0))};
}

Vec3 to_true_direction(const MeasuredResponse& response, const Vec3& k2) {
  if (!response.distorted()) return k2;
  const double r2 = k2.x * k2.x + k2.y * k2.y;
  // A negative kappa (a lens that records directions inwards) may take a grazing direction past
  // the rim: it is read at the horizon.
  const double r = std::sqrt(r2);
  const double scale = r > 0.0 ? std::min(1.0 - response.distortion * r2 * r2, 1.0 / r) : 1.0;
  const double x = k2.x * scale, y = k2.y * scale;
  return Vec3{x, y, std::sqrt(std::max(1.0 - x * x - y * y, 0.0))};
}

Vec3 to_sample_frame(const MeasuredResponse& response, const Vec3& k) {
  if (!response.tilted()) return k;
  // Rodrigues' rotation of n onto z: v = n x z, R = I + [v]x + [v]x^2 / (1 + n.z).
  const Vec3 n = response.normal();
  const Vec3 v{n.y, -n.x, 0.0};
  const Vec3 vk{v.y * k.z - v.z * k.y, v.z * k.x - v.x * k.z, v.x * k.y - v.y * k.x};
  const Vec3 vvk{v.y * vk.z - v.z * vk.y, v.z * vk.x - v.x * vk.z, v.x * vk.y - v.y * vk.x};
  return k + vk + vvk * (1.0 / (1.0 + n.z));
}

DiskAxis incidence_axis(const Vec3& k1, const Vec3& k2) {
  for (const Vec3* k : {&k1, &k2}) {
    const double length = std::hypot(k->x, k->y);
    if (length > 1e-9) return {k->x / length, k->y / length};
  }
  return {};
}

LobeWidths lobe_widths(double alpha, const Vec3& k1, const Vec3& k2, SpotChart chart) {
  const double half = 2.0 * 0.64 * alpha;  // theta_o half width
  const Vec3 h = half_vector(k1, k2);
  LobeWidths w;
  w.along = std::max(chart == SpotChart::disk ? half * std::max(k2.z, 0.0) : half, kMinWidth);
  w.across = std::max(half * std::clamp(k1.dot(h), 0.0, 1.0), kMinWidth);
  return w;
}

void response_nodes(const MeasuredResponse& response, const Vec3& k1, const Vec3& k2, const LobeWidths& widths,
                    std::vector<ResponseNode>& out) {
  out.clear();
  if (!response.blurred()) {
    out.push_back({k2, 1.0});
    return;
  }
  const double sigma = response.disk_sigma;
  // The rule's first axis: along the plane of incidence.
  const DiskAxis axis = incidence_axis(k1, k2);
  const double ax = axis.x, ay = axis.y;
  const int na = nodes_along(sigma, widths.along), nb = nodes_along(sigma, widths.across);
  // The sphere chart's tangent basis at k2: t1 along the plane of incidence, t2 across it.
  Vec3 t1{ax, ay, 0.0};
  t1 = (t1 - k2 * k2.dot(t1)).normalized();
  if (!(t1.length() > 0.5)) t1 = Vec3{1.0, 0.0, 0.0};
  const Vec3 t2{k2.y * t1.z - k2.z * t1.y, k2.z * t1.x - k2.x * t1.z, k2.x * t1.y - k2.y * t1.x};
  const double step_a = 2.0 * kReach * sigma / na, step_b = 2.0 * kReach * sigma / nb;
  double total = 0.0;
  for (int a = 0; a < na; ++a) {
    const double along = (a - (na - 1) / 2) * step_a;
    for (int b = 0; b < nb; ++b) {
      const double across = (b - (nb - 1) / 2) * step_b;
      // Within the circle of radius kReach sigma (the square's corners carry 1e-5 of the mass).
      if (along * along + across * across > kReach * kReach * sigma * sigma) continue;
      Vec3 node;
      if (response.chart == SpotChart::disk) {
        const double x = k2.x + along * ax - across * ay;
        const double y = k2.y + along * ay + across * ax;
        const double r2 = x * x + y * y;
        if (r2 >= kRimRadiusSquared) continue;
        node = Vec3{x, y, std::sqrt(1.0 - r2)};
      } else {
        // The exponential map: the offset's length is the angle from k2.
        const double angle = std::hypot(along, across);
        const Vec3 direction = angle > 0.0 ? (t1 * (along / angle) + t2 * (across / angle)) : t1;
        node = k2 * std::cos(angle) + direction * std::sin(angle);
        if (node.z * node.z <= 1.0 - kRimRadiusSquared || node.z <= 0.0) continue;
      }
      const double w = std::exp(-0.5 * (along * along + across * across) / (sigma * sigma));
      out.push_back({node, w});
      total += w;
    }
  }
  if (out.empty()) {
    out.push_back({k2, 1.0});
    return;
  }
  for (ResponseNode& n : out) n.weight /= total;
}

AsMeasuredBrdf::AsMeasuredBrdf(std::shared_ptr<const FittedBrdf> material, const MeasuredResponse& response)
    : material_(std::move(material)), response_(response) {
  if (!material_) throw InvalidArgument("AsMeasuredBrdf: no material");
  if (!(response_.disk_sigma >= 0.0) || response_.disk_sigma > kMaxDiskSigma) {
    throw InvalidArgument("AsMeasuredBrdf: disk_sigma must be in [0, 0.1]");
  }
  if (!(std::abs(response_.tilt_x) <= kMaxTilt && std::abs(response_.tilt_y) <= kMaxTilt)) {
    throw InvalidArgument("AsMeasuredBrdf: tilt_x and tilt_y must be in [-0.02, 0.02]");
  }
  for (const DensityParameters& lobe : material_->parameters().lobes) {
    alpha_ = std::min({alpha_, lobe.alpha_x, lobe.alpha_y});
  }
}

std::optional<Rgb> AsMeasuredBrdf::evaluate(const Vec3& k1, const Vec3& recorded) const {
  if (response_.identity()) return material_->evaluate(k1, recorded);
  const Vec3 k2 = to_true_direction(response_, recorded);
  const Vec3 s1 = to_sample_frame(response_, k1), s2 = to_sample_frame(response_, k2);
  const std::optional<Rgb> material = material_->evaluate(s1, s2);
  if (!response_.blurred() || !material || s1.z <= 0.0 || k2.z <= 0.0) return material;
  thread_local std::vector<ResponseNode> nodes;
  response_nodes(response_, k1, k2, lobe_widths(alpha_, s1, s2, response_.chart), nodes);
  const Rgb nominal = material_->specular(s1, s2);
  Rgb out = *material;
  for (int c = 0; c < 3; ++c) out[c] -= nominal[c];
  for (const ResponseNode& n : nodes) {
    const Rgb s = material_->specular(s1, to_sample_frame(response_, n.k2));
    for (int c = 0; c < 3; ++c) out[c] += n.weight * s[c];
  }
  for (int c = 0; c < 3; ++c) out[c] = std::max(out[c], 0.0);
  return out;
}

std::shared_ptr<const BrdfFunction> as_measured(const FitParameters& parameters) {
  auto material = std::make_shared<FittedBrdf>(parameters);
  if (parameters.response.identity()) return material;
  return std::make_shared<AsMeasuredBrdf>(std::move(material), parameters.response);
}

}  // namespace brdfmap
