// The coated-paint truth (coated_paint.h).
#include "synth/coated_paint.h"

#include <algorithm>
#include <cmath>
#include <string>

#include "math/errors.h"

namespace brdfmap {

namespace {

double ggx(const Vec3& k1, const Vec3& k2, const Vec3& h, double alpha) {
  const double a2 = alpha * alpha;
  const double d = h.z * h.z * (a2 - 1.0) + 1.0;
  const double density = a2 / (kPi * d * d);
  auto g1 = [a2](double c) { return 2.0 * c / (c + std::sqrt(a2 + (1.0 - a2) * c * c)); };
  return density * g1(k1.z) * g1(k2.z) / (4.0 * k1.z * k2.z);
}

}  // namespace

CoatedPaint::CoatedPaint(const CoatedPaintParameters& p) : parameters_(p) {
  if (!(p.eta > 1.0 && p.eta < 4.0)) throw InvalidArgument("CoatedPaint: eta must be in (1, 4)");
  if (!(p.alpha > 0.0 && p.alpha <= 1.0)) throw InvalidArgument("CoatedPaint: alpha must be in (0, 1]");
  if (!(p.alpha_2 > 0.0 && p.alpha_2 <= 1.0)) throw InvalidArgument("CoatedPaint: alpha_2 must be in (0, 1]");
  if (!(p.second_weight >= 0.0 && p.second_weight <= 1.0)) {
    throw InvalidArgument("CoatedPaint: second_weight must be in [0, 1]");
  }
  if (!(p.aperture >= 0.0 && p.aperture <= 0.2)) throw InvalidArgument("CoatedPaint: aperture must be in [0, 0.2] rad");
  for (double r : p.rho_d) {
    if (!(r >= 0.0 && r <= 1.0)) throw InvalidArgument("CoatedPaint: rho_d must be in [0, 1]");
  }
  const double t = 1.0 - fresnel(1.0);
  normal_transmission_squared_ = t * t;
}

double CoatedPaint::fresnel(double c) const {
  c = std::clamp(c, 0.0, 1.0);
  const double eta = parameters_.eta;
  const double g = std::sqrt(eta * eta - 1.0 + c * c);
  const double a = (g - c) / (g + c);
  const double b = (c * (g + c) - 1.0) / (c * (g - c) + 1.0);
  return 0.5 * a * a * (1.0 + b * b);
}

Rgb CoatedPaint::point_value(const Vec3& k1, const Vec3& k2) const {
  Rgb out{0.0, 0.0, 0.0};
  if (k1.z <= 0.0 || k2.z <= 0.0) return out;
  const Vec3 h = half_vector(k1, k2);
  const double w = parameters_.second_weight;
  const double lobe = (1.0 - w) * ggx(k1, k2, h, parameters_.alpha) + (w > 0.0 ? w * ggx(k1, k2, h, parameters_.alpha_2) : 0.0);
  const double specular = fresnel(k1.dot(h)) * lobe;
  const double body = (1.0 - fresnel(k1.z)) * (1.0 - fresnel(k2.z)) / normal_transmission_squared_;
  for (int c = 0; c < 3; ++c) out[c] = specular + parameters_.rho_d[c] / kPi * body;
  return out;
}

std::optional<Rgb> CoatedPaint::evaluate(const Vec3& k1, const Vec3& k2) const {
  if (k1.z <= 0.0 || k2.z <= 0.0) return Rgb{0.0, 0.0, 0.0};
  if (parameters_.aperture <= 0.0) return point_value(k1, k2);
  // The detector: k2 and two rings of 8 directions at half and full aperture, in a frame about k2.
  const Vec3 helper = std::abs(k2.z) < 0.9 ? Vec3{0.0, 0.0, 1.0} : Vec3{1.0, 0.0, 0.0};
  const Vec3 u = helper.cross(k2).normalized();
  const Vec3 v = k2.cross(u);
  Rgb sum = point_value(k1, k2);
  int count = 1;
  for (double fraction : {0.5, 1.0}) {
    const double angle = fraction * parameters_.aperture;
    for (int j = 0; j < 8; ++j) {
      const double phi = kTwoPi * j / 8.0;
      const Vec3 d = (k2 * std::cos(angle) + (u * std::cos(phi) + v * std::sin(phi)) * std::sin(angle)).normalized();
      // Directions of the cone below the horizon see nothing.
      const Rgb value = point_value(k1, d);
      for (int c = 0; c < 3; ++c) sum[c] += value[c];
      ++count;
    }
  }
  for (double& s : sum) s /= count;
  return sum;
}

}  // namespace brdfmap
