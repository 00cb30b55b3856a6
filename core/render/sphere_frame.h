// Per-pixel geometry of the orthographic unit-sphere preview (scene frame: see scene_light.h).
//
// Pixel (column c, row r) of an image of `size` x `size` pixels has its centre at
//   x = (2c + 1) / size - 1,   y = 1 - (2r + 1) / size
// (row 0 is the top of the image, image y points up). The pixel is on the sphere when
// x^2 + y^2 <= 1; its normal is n = (x, y, sqrt(1 - x^2 - y^2)).
//
// Tangent field. The base tangent t0 is the projection of the scene +x axis onto the tangent
// plane, t0 = normalize(x_axis - (x_axis . n) n). It is smooth on the whole open visible
// hemisphere (z > 0) and only degenerates at the two limb points n = (+-1, 0, 0), which no
// pixel centre reaches. At the centre of the sphere t0 = +x. `tangent_angle` rotates t0 about
// n counter-clockwise as seen from the camera: t = cos(a) t0 + sin(a) (n x t0), b = n x t.
// The local frame (t, b, n) is the BRDF frame of core/math/conventions.h (t = +x, n = +z).
#pragma once

#include <optional>

#include "math/conventions.h"

namespace brdfmap {

/// Orthonormal surface frame at one point of the sphere, in scene coordinates.
struct SurfaceFrame {
  Vec3 normal;     ///< n, outward unit normal (the local +z)
  Vec3 tangent;    ///< t, the local +x (the rotated tangent field)
  Vec3 bitangent;  ///< b = n x t, the local +y

  /// Scene direction -> local BRDF frame (tangent = +x, bitangent = +y, normal = +z).
  Vec3 to_local(const Vec3& scene_direction) const {
    return {scene_direction.dot(tangent), scene_direction.dot(bitangent),
            scene_direction.dot(normal)};
  }
  /// Local BRDF-frame direction -> scene direction.
  Vec3 to_scene(const Vec3& local_direction) const {
    return tangent * local_direction.x + bitangent * local_direction.y + normal * local_direction.z;
  }
};

/// Scene x of the centre of pixel column `column` in a `size`-pixel-wide image.
inline double pixel_center_x(int column, int size) { return (2.0 * column + 1.0) / size - 1.0; }
/// Scene y of the centre of pixel row `row` (row 0 at the top) in a `size`-pixel-high image.
inline double pixel_center_y(int row, int size) { return 1.0 - (2.0 * row + 1.0) / size; }

/// Frame of the sphere point seen at scene (x, y), or std::nullopt when x^2 + y^2 > 1 (off the
/// sphere). `tangent_angle` (radians) rotates the base tangent field documented above.
std::optional<SurfaceFrame> sphere_surface_frame(double x, double y, double tangent_angle);
/// The same frame with cos and sin of the tangent angle given (a renderer computes them once
/// per image rather than once per pixel); identical values.
std::optional<SurfaceFrame> sphere_surface_frame(double x, double y, double cos_tangent_angle,
                                                 double sin_tangent_angle);

}  // namespace brdfmap
