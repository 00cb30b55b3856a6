// Directional lights of the preview scene (docs/method.md section 3, eq. 22-23).
//
// Scene frame (used by every file in core/render):
//   * +x points right in the image, +y up in the image, +z from the sphere towards the camera.
//   * The camera is orthographic and looks along -z; the view direction k2 is +z everywhere.
//   * A scene direction given as (theta, phi) has theta measured from +z (the view direction)
//     and phi from +x towards +y: (theta, phi) = (0, 0) is a light at the camera, (90, 0) a
//     light from the right, (90, 90) a light from the top. Degrees only at the edges
//     (directional_light_from_degrees); radians and unit vectors inside.
#pragma once

#include <vector>

#include "math/conventions.h"

namespace brdfmap {

/// A distant light seen from every surface point under the same direction.
/// Its contribution to a pixel is f_r(k1, k2) * radiance * solid_angle * cos(theta_i), i.e. a
/// small uniformly bright disc of solid angle `solid_angle` sr and radiance `radiance`.
struct DirectionalLight {
  Vec3 direction{0.0, 0.0, 1.0};  ///< unit vector towards the light, scene frame
  Rgb radiance{1.0, 1.0, 1.0};    ///< L per channel (linear)
  double solid_angle = 1.0;       ///< omega (sr); only the product radiance * omega matters
};

/// Light from scene angles in degrees (theta from the view axis +z, phi from +x towards +y).
/// Throws InvalidArgument when an angle is not finite, theta is outside [0, 180], the solid
/// angle is not positive or a radiance is negative or not finite.
DirectionalLight directional_light_from_degrees(double theta_degrees, double phi_degrees,
                                                const Rgb& radiance = {1.0, 1.0, 1.0},
                                                double solid_angle = 1.0);

/// Checks a light set before rendering: unit directions (|d| within 1e-6 of 1), finite
/// non-negative radiance, positive finite solid angle. Throws InvalidArgument naming the
/// index of the first bad light and the field.
void validate_lights(const std::vector<DirectionalLight>& lights);

/// Total radiant power sum_i L_i * omega_i per channel (what env-map reduction preserves).
Rgb total_power(const std::vector<DirectionalLight>& lights);

}  // namespace brdfmap
