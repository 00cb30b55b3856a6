// Orthographic preview of a unit sphere under directional lights (docs/method.md section 3).
//
//   P(pixel) = sum_i f_r(k1_i, k2) L_i omega_i cos(theta_i)
//
// with k1_i, k2 in the pixel's local frame (sphere_frame.h) and cos(theta_i) = k1_i . n. This
// is eq. 22 for a measured table and eq. 23 with the cosine restored on the specular term
// for a fitted model (the printed eq. 23 drops it; docs/method.md section 3). A convex sphere under
// directional lights has no inter-reflection and no cast shadow, so every pixel is shaded
// directly; nothing is ray traced.
//
// Rules, per on-sphere pixel:
//   * a light with cos(theta_i) <= 0 is below the local horizon and contributes nothing (its
//     BRDF is not evaluated);
//   * at the exact limb (view cosine n.z == 0) the pixel is black and not a hole: the BRDF is
//     only defined for directions strictly above the surface;
//   * HOLE: the pixel is a hole when the BRDF returns std::nullopt for at least one light above
//     the horizon (e.g. the measured table has no data there). A hole's RGB is 0 and it is
//     flagged in `hole`; callers must draw holes from the mask, never read them as black.
//   * off-sphere pixels (x^2 + y^2 > 1) are 0, not covered, not holes.
#pragma once

#include <cstdint>
#include <functional>
#include <vector>

#include "table/brdf_function.h"
#include "render/scene_light.h"
#include "render/sphere_frame.h"

namespace brdfmap {

/// Options of render_sphere(). Every field has a default; validate() is called by the renderer.
struct RenderOptions {
  int size = 256;              ///< image width = height in pixels, 1..8192
  double tangent_angle = 0.0;  ///< rotation of the tangent field about n (radians, sphere_frame.h)
  /// Worker threads, each shading whole rows; 1 = shade on the calling thread only,
  /// 0 = std::thread::hardware_concurrency(). At most 256.
  int threads = 1;
  /// Polled once per row from the worker threads; returning false stops the render and
  /// render_sphere() throws Cancelled. Empty = never cancel. Must be thread-safe.
  std::function<bool()> keep_going;
  /// Called from the worker thread that shaded row `row`, right after the row is complete;
  /// empty = nothing. Rows complete in no promised order. Must be thread-safe. Lets a consumer
  /// (the PNG encoder of render_sphere_png, image_io.h) work on finished rows while the render
  /// goes on.
  std::function<void(int row)> row_done;

  /// Throws InvalidArgument naming the field when a value is out of range.
  void validate() const;
};

/// Linear float RGB image with its masks; row 0 is the top of the image, pixels row-major.
struct RenderImage {
  int size = 0;                         ///< width = height
  std::vector<float> rgb;               ///< 3 floats per pixel, linear, R G B
  std::vector<std::uint8_t> on_sphere;  ///< coverage mask: 1 where x^2 + y^2 <= 1
  std::vector<std::uint8_t> hole;       ///< 1 where the pixel is a hole (see the rules above)
  std::size_t covered_pixels = 0;       ///< number of on_sphere pixels
  std::size_t hole_pixels = 0;          ///< number of hole pixels

  /// Flat pixel index of (row, column) into on_sphere / hole (x3 into rgb).
  std::size_t index(int row, int column) const {
    return static_cast<std::size_t>(row) * static_cast<std::size_t>(size) +
           static_cast<std::size_t>(column);
  }
};

/// Shades one sphere point: the frame is the pixel's, `view_local` its view direction k2 in the
/// local frame. Returns std::nullopt for a hole (see the rules above). Exposed so tests and
/// callers can check single pixels against the same rule.
std::optional<Rgb> shade_sphere_point(const BrdfFunction& brdf,
                                      const std::vector<DirectionalLight>& lights,
                                      const SurfaceFrame& frame);

/// Renders the sphere. `brdf.evaluate` is called concurrently from `options.threads` threads.
/// Throws InvalidArgument for bad options or lights (validate_lights), Cancelled when
/// `options.keep_going` returns false; exceptions thrown by the BRDF propagate.
RenderImage render_sphere(const BrdfFunction& brdf, const std::vector<DirectionalLight>& lights,
                          const RenderOptions& options = {});

/// render_sphere() into `image`, which the caller owns: its buffers are sized (and zeroed)
/// before the first row is shaded and do not move afterwards, so another thread may read a row
/// once `options.row_done` has reported it. Same pixels as render_sphere(); the counts
/// (covered_pixels, hole_pixels) are set at the end. Throws as render_sphere().
void render_sphere_into(const BrdfFunction& brdf, const std::vector<DirectionalLight>& lights,
                        const RenderOptions& options, RenderImage& image);

}  // namespace brdfmap
