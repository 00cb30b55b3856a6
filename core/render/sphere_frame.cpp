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
  Vec3 base = (Vec3{1.0, 0.0, 0.0} - n * n.x);
  // Guard: at n = (+-1, 0, 0) the projection of +x vanishes; fall back to the projection of
  // +y so the frame stays orthonormal (pixel centres never land there, see the header).
  if (base.length() < 1e-12) base = Vec3{0.0, 1.0, 0.0} - n * n.y;
  base = base.normalized();
  const Vec3 rotated_quarter = n.cross(base);
  frame.tangent =
      (base * cos_tangent_angle + rotated_quarter * sin_tangent_angle).normalized();
  frame.bitangent = n.cross(frame.tangent);
  return frame;
}

}  // namespace brdfmap
