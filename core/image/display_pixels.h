// Internal to brdfmap_image: a render turned into the 8-bit sRGB pixels of the PNG rule in
// image_io.h (tone mapping, hole checkerboard, background grey). Shared by the PNG encoder of
// the previews and by the comparison sheet of the image plug-in.
#pragma once

#include <vector>

#include "image/image_io.h"

namespace brdfmap::image_detail {

/// tone_map_to_srgb8 of a value already multiplied by 2^exposure_ev, by a search among the
/// 255 values where the code changes instead of the sRGB curve itself: the same code for every
/// input (tested), several times faster per pixel.
unsigned char srgb8_of_scaled(double scaled_linear);

/// srgb8_of_scaled(linear) for a float that no exposure scales (exposure 0), through a table
/// indexed by the float's bits: the same code for every float (tested over every float from the
/// first step to 1); a 512 x 512 preview's conversion takes half the instructions of the search.
/// The PNG encoder's path at exposure 0.
unsigned char srgb8_of_unscaled_float(float linear);

/// The 3 * image.size display codes (R, G, B per pixel) of row `row` of `image` into `out`, as
/// render_to_srgb8 has them; `options` must be valid (PngOptions::validate). Safe to call
/// concurrently (the PNG encoder converts the rows of its bands in parallel).
void render_row_to_srgb8(const RenderImage& image, const PngOptions& options, int row,
                         unsigned char* out);

/// 3 bytes (R, G, B) per pixel, rows top to bottom: the display codes of `image` under
/// `options` (validated; InvalidArgument when they are out of range).
std::vector<unsigned char> render_to_srgb8(const RenderImage& image, const PngOptions& options);

}  // namespace brdfmap::image_detail
