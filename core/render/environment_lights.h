// Environment map -> a finite set of directional lights (docs/method.md section 3: "an environment
// map is approximated by a finite set of them").
//
// Lat-long mapping (scene frame of scene_light.h, +y up, camera on +z):
//   pixel (column c, row r) of a W x H map covers polar angles from +y in
//   [pi r / H, pi (r + 1) / H] and azimuths psi in [2 pi c / W - pi, 2 pi (c + 1) / W - pi];
//   direction(theta, psi) = (sin theta sin psi, cos theta, -sin theta cos psi).
//   Row 0 is the zenith (+y); the centre column looks along -z (behind the sphere, away from
//   the camera), the left and right edges along +z (behind the camera), the column at 3/4 of
//   the width along +x. Pixel solid angle: (2 pi / W) (cos theta_top - cos theta_bottom).
//
// Reduction scheme: median cut (Debevec 2005) on the weight w = luminance x pixel solid angle,
// luminance = 0.2126 R + 0.7152 G + 0.0722 B.
//   1. Start with one region, the whole map.
//   2. Until there are K regions: take the region with the largest total w that still has more
//      than one pixel; cut it across its longer side (angular extent, the width scaled by
//      sin theta at the region's middle row) at the row or column that splits its w most
//      evenly (each half keeps at least one pixel line).
//   3. Each region becomes one light: direction = normalised w-weighted mean of its pixel
//      directions (the region centre when that mean vanishes), solid angle omega = the region's
//      solid angle, radiance L = (sum over pixels of RGB x pixel solid angle) / omega. So
//      L * omega equals the region's total power per channel exactly, and the lights' total
//      power equals the map's. Regions with zero power are dropped (they light nothing), so
//      the result has at most K lights.
#pragma once

#include <vector>

#include "math/conventions.h"
#include "render/scene_light.h"

namespace brdfmap {

/// A lat-long environment map as plain linear float RGB, row 0 at the top (+y).
struct LatLongImage {
  int width = 0;
  int height = 0;
  std::vector<float> rgb;  ///< 3 floats per pixel, row-major
};

/// Scene direction of lat-long coordinates u = column fraction in [0, 1] (left to right) and
/// v = row fraction in [0, 1] (top to bottom), per the mapping above.
Vec3 latlong_direction(double u, double v);

/// Solid angle (sr) of one pixel of row `row` in a map of `width` x `height` pixels.
double latlong_pixel_solid_angle(int row, int width, int height);

/// Sum over pixels of RGB x pixel solid angle (negative values counted as 0, as the reduction
/// does). Throws like reduce_environment_median_cut for malformed maps.
Rgb latlong_total_power(const LatLongImage& map);

/// Reduces `map` to at most `light_count` lights by the median-cut scheme above.
/// Negative pixel values are treated as 0 (they come from filtering artefacts and cannot be
/// emitted power). Throws InvalidArgument when light_count is outside 1..4096, the dimensions do
/// not match the data size, or a pixel is not finite (naming its column, row and channel).
std::vector<DirectionalLight> reduce_environment_median_cut(const LatLongImage& map,
                                                            int light_count);

}  // namespace brdfmap
