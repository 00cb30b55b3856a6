#include "render/scene_light.h"

#include <cmath>
#include <string>

#include "math/errors.h"

namespace brdfmap {

DirectionalLight directional_light_from_degrees(double theta_degrees, double phi_degrees,
                                                const Rgb& radiance, double solid_angle) {
  if (!std::isfinite(theta_degrees) || theta_degrees < 0.0 || theta_degrees > 180.0) {
    throw InvalidArgument("light theta: expected degrees in [0, 180], got " +
                          std::to_string(theta_degrees));
  }
  if (!std::isfinite(phi_degrees)) {
    throw InvalidArgument("light phi: expected finite degrees, got " + std::to_string(phi_degrees));
  }
  DirectionalLight light;
  light.direction =
      direction_from_spherical(degrees_to_radians(theta_degrees), degrees_to_radians(phi_degrees));
  light.radiance = radiance;
  light.solid_angle = solid_angle;
  validate_lights({light});
  return light;
}

void validate_lights(const std::vector<DirectionalLight>& lights) {
  for (std::size_t i = 0; i < lights.size(); ++i) {
    const DirectionalLight& light = lights[i];
    const std::string where = "light " + std::to_string(i) + ": ";
    const double length = light.direction.length();
    if (!std::isfinite(length) || std::fabs(length - 1.0) > 1e-6) {
      throw InvalidArgument(where +
                            "direction must be a unit vector, |d| = " + std::to_string(length));
    }
    for (int c = 0; c < 3; ++c) {
      if (!std::isfinite(light.radiance[c]) || light.radiance[c] < 0.0) {
        throw InvalidArgument(where + "radiance channel " + std::to_string(c) +
                              " must be finite and >= 0, got " + std::to_string(light.radiance[c]));
      }
    }
    if (!std::isfinite(light.solid_angle) || light.solid_angle <= 0.0) {
      throw InvalidArgument(where + "solid angle must be finite and > 0, got " +
                            std::to_string(light.solid_angle));
    }
  }
}

Rgb total_power(const std::vector<DirectionalLight>& lights) {
  Rgb total{0.0, 0.0, 0.0};
  for (const auto& light : lights) {
    for (int c = 0; c < 3; ++c) total[c] += light.radiance[c] * light.solid_angle;
  }
  return total;
}

}  // namespace brdfmap
