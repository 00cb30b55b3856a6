#include "render/sphere_frame.h"

#include <cmath>

namespace brdfmap {

std::optional<SurfaceFrame> sphere_surface_frame(double x, double y, double tangent_angle) {
  return sphere_surface_frame(x, y, std::cos(tangent_angle), std::sin(tangent_angle));
}

std::optional<SurfaceFrame> sphere_surface_frame(double x, double y, double cos_tangent_angle,
                                                 double sin_tangent_angle) {
  const double r2 = x * x + y * y;
  if (r2 > 1.0) return std::nullopt;
  SurfaceFrame frame;
  // r2 <= 1 here, so the root is real; max() only absorbs rounding at the limb.
  frame.normal = Vec3{x, y, std::sqrt(std::max(0.0, 1.0 - r2))};
  const Vec3& n = frame.normal;
  // The projection of +x, x_axis - n_x n = (1 - x^2, -x y, -x z), has length sqrt(1 - x^2)
  // (|n| = 1), so it is normalised by that root alone; the rotated tangent is a combination
  // of two orthogonal unit vectors with cos^2 + sin^2 = 1, a unit vector already. Why not
  // normalize() them: the preview shades every pixel through this frame, and the two square
  // roots and divisions per pixel this saves were a sixth of a one-light preview's time.
  const double projected = 1.0 - x * x;
  Vec3 base;
  if (projected > 1e-24) {
    const double inverse = 1.0 / std::sqrt(projected);
    base = Vec3{projected * inverse, -x * y * inverse, -x * n.z * inverse};
  } else {
    // Guard: at n = (+-1, 0, 0) the projection of +x vanishes; fall back to the projection of
    // +y so the frame stays orthonormal (pixel centres never land there, see the header).
    base = (Vec3{0.0, 1.0, 0.0} - n * n.y).normalized();
  }
  const Vec3 rotated_quarter = n.cross(base);
  frame.tangent = base * cos_tangent_angle + rotated_quarter * sin_tangent_angle;
  frame.bitangent = n.cross(frame.tangent);
  return frame;
}

}  // namespace brdfmap
