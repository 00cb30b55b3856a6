// How closely a written RGL tensor file (export/rgl_writer.h) reproduces the BRDF it was
// written from, evaluated as Mitsuba 3's and pbrt-v4's loaders interpolate it (the decoder of
// formats/rgl_format.h, written from their loaders, not from the writer).
//
// The measure is a log RMS with an offset of 1e-3 per sr,
//   sqrt( mean over pairs and channels of log((f_file + 1e-3) / (f + 1e-3))^2 ),
// negative values clamped at 0 (as the loaders do), over direction pairs k_i, k_o drawn
// uniformly (by solid angle) on the hemisphere, both above 1 deg elevation; also over the
// pairs with both directions within theta_max of the normal. A fixed seed makes it
// reproducible.
#pragma once

#include <random>

#include "formats/rgl_format.h"
#include "table/brdf_function.h"

namespace brdfmap {

struct RglRoundTrip {
  double hemisphere = 0.0;  ///< log RMS over all pairs
  double within = 0.0;      ///< log RMS over the pairs with both directions within theta_max
};

/// A direction uniform over the upper hemisphere (by solid angle): the pairs' sampler.
Vec3 uniform_hemisphere_direction(std::mt19937& rng);

/// The log RMS of `file` against `brdf` over `pairs` pairs (header comment), seed `seed`.
/// Throws InvalidArgument for pairs < 1 or theta_max_deg outside (1, 90].
RglRoundTrip rgl_round_trip(const RglMaterial& file, const BrdfFunction& brdf, int pairs,
                            double theta_max_deg = 80.0, unsigned seed = 7);

}  // namespace brdfmap
