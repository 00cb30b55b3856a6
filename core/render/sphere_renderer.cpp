#include "render/sphere_renderer.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <string>
#include <thread>
#include <vector>

#include "math/errors.h"
#include "math/work_threads.h"

namespace brdfmap {

void RenderOptions::validate() const {
  if (size < 1 || size > 8192) {
    throw InvalidArgument("render option size: expected 1..8192 pixels, got " +
                          std::to_string(size));
  }
  if (!std::isfinite(tangent_angle)) {
    throw InvalidArgument("render option tangent_angle: expected a finite angle");
  }
  if (threads < 0 || threads > 256) {
    throw InvalidArgument("render option threads: expected 0..256, got " + std::to_string(threads));
  }
}

std::optional<Rgb> shade_sphere_point(const BrdfFunction& brdf,
                                      const std::vector<DirectionalLight>& lights,
                                      const SurfaceFrame& frame) {
  Rgb sum{0.0, 0.0, 0.0};
  const Vec3 view_local = frame.to_local(Vec3{0.0, 0.0, 1.0});
  // Exactly at the limb the view is tangent to the surface: the BRDF is undefined there and
  // the projected area is zero, so the pixel is black rather than a hole.
  if (view_local.z <= 0.0) return sum;
  for (const DirectionalLight& light : lights) {
    const Vec3 light_local = frame.to_local(light.direction);
    const double cos_theta_i = light_local.z;
    // Below the local horizon the light does not reach the surface point.
    if (cos_theta_i <= 0.0) continue;
    const std::optional<Rgb> f_r = brdf.evaluate(light_local, view_local);
    if (!f_r) return std::nullopt;
    const double weight = light.solid_angle * cos_theta_i;
    for (int c = 0; c < 3; ++c) sum[c] += (*f_r)[c] * light.radiance[c] * weight;
  }
  return sum;
}

namespace {

/// Per-thread buffers of shade_row(), sized once per render so no pixel allocates.
struct RowScratch {
  std::vector<Vec3> light_local;             ///< k1 of the lights above the pixel's horizon
  std::vector<const DirectionalLight*> lit;  ///< those lights, in the order of `lights`
  std::vector<Rgb> f_r;                      ///< f_r(k1, k2) of each of them
  explicit RowScratch(std::size_t lights) : light_local(lights), lit(lights), f_r(lights) {}
};

/// Shades one image row into `image` (rows are disjoint, so no locking is needed). The rule
/// and the arithmetic are shade_sphere_point()'s, in the same order, so the pixels equal it
/// exactly; the BRDF is asked for all of a pixel's lights at once (evaluate_view) so that it
/// can share the work that depends on the view direction alone.
void shade_row(const BrdfFunction& brdf, const std::vector<DirectionalLight>& lights,
               double cos_tangent, double sin_tangent, int row, RenderImage& image,
               RowScratch& scratch) {
  const double y = pixel_center_y(row, image.size);
  for (int column = 0; column < image.size; ++column) {
    const double x = pixel_center_x(column, image.size);
    const std::optional<SurfaceFrame> frame = sphere_surface_frame(x, y, cos_tangent, sin_tangent);
    if (!frame) continue;
    const std::size_t i = image.index(row, column);
    image.on_sphere[i] = 1;
    const Vec3 view_local = frame->to_local(Vec3{0.0, 0.0, 1.0});
    // The limb: black, not a hole (see shade_sphere_point).
    if (view_local.z <= 0.0) continue;
    std::size_t count = 0;
    for (const DirectionalLight& light : lights) {
      const Vec3 light_local = frame->to_local(light.direction);
      if (light_local.z <= 0.0) continue;
      scratch.light_local[count] = light_local;
      scratch.lit[count] = &light;
      ++count;
    }
    if (count > 0 &&
        !brdf.evaluate_view(view_local, scratch.light_local.data(), count, scratch.f_r.data())) {
      image.hole[i] = 1;
      continue;
    }
    Rgb sum{0.0, 0.0, 0.0};
    for (std::size_t k = 0; k < count; ++k) {
      const DirectionalLight& light = *scratch.lit[k];
      const double weight = light.solid_angle * scratch.light_local[k].z;
      for (int c = 0; c < 3; ++c) sum[c] += scratch.f_r[k][c] * light.radiance[c] * weight;
    }
    for (int c = 0; c < 3; ++c) image.rgb[3 * i + c] = static_cast<float>(sum[c]);
  }
}

}  // namespace

RenderImage render_sphere(const BrdfFunction& brdf, const std::vector<DirectionalLight>& lights,
                          const RenderOptions& options) {
  RenderImage image;
  render_sphere_into(brdf, lights, options, image);
  return image;
}

void render_sphere_into(const BrdfFunction& brdf, const std::vector<DirectionalLight>& lights,
                        const RenderOptions& options, RenderImage& image) {
  options.validate();
  validate_lights(lights);
  image.size = options.size;
  image.covered_pixels = 0;
  image.hole_pixels = 0;
  const std::size_t pixels = static_cast<std::size_t>(options.size) * options.size;
  image.rgb.assign(3 * pixels, 0.0f);
  image.on_sphere.assign(pixels, 0);
  image.hole.assign(pixels, 0);

  int thread_count = options.threads;
  if (thread_count == 0) thread_count = static_cast<int>(std::thread::hardware_concurrency());
  // hardware_concurrency() may report 0 when unknown; more threads than rows would idle.
  thread_count = std::clamp(thread_count, 1, options.size);

  // Rows are handed out one at a time so the short rows near the poles balance the long ones.
  std::atomic<int> next_row{0};
  std::atomic<bool> stop{false};
  std::atomic<bool> cancelled{false};
  const double cos_tangent = std::cos(options.tangent_angle);
  const double sin_tangent = std::sin(options.tangent_angle);
  run_on_threads(thread_count, stop, [&](std::atomic<bool>& stopping) {
    RowScratch scratch(lights.size());
    for (;;) {
      if (stopping.load()) return;
      const int row = next_row.fetch_add(1);
      if (row >= options.size) return;
      if (options.keep_going && !options.keep_going()) {
        cancelled = true;
        stopping = true;
        return;
      }
      shade_row(brdf, lights, cos_tangent, sin_tangent, row, image, scratch);
      if (options.row_done) options.row_done(row);
    }
  });
  if (cancelled) throw Cancelled("render cancelled by its caller");

  for (std::size_t i = 0; i < pixels; ++i) {
    image.covered_pixels += image.on_sphere[i];
    image.hole_pixels += image.hole[i];
  }
}

}  // namespace brdfmap
