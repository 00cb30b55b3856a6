// A PNG encoder for 8-bit RGB images that streams rows through zlib: each row is filtered
// (PNG filter type 1, "Sub": every byte minus the byte of the pixel to its left) and deflated
// as it is produced, at zlib's fastest level with its run-length strategy. The previews and
// plots of brdfmap are smooth shading on a flat background, where Sub turns the background and
// the slow gradients into runs of zeros and small values that run-length deflate compresses
// well at a fraction of the time of the adaptive filters and the default level.
//
// The file holds IHDR (colour type 2, 8 bits, no interlace), an sRGB chunk (rendering intent
// perceptual: the codes are sRGB-encoded), one IDAT and IEND. No time stamp: the same pixels
// always give the same bytes.
#pragma once

#include <cstddef>
#include <vector>

namespace brdfmap::image_detail {

/// PNG bytes of `width` x `height` pixels, 3 bytes (R, G, B) per pixel, rows top to bottom with
/// no padding (`pixels` holds 3 * width * height bytes). Throws InvalidArgument for a size below
/// 1 or above 65535, std::runtime_error when zlib fails.
std::vector<unsigned char> encode_png_rgb8(const unsigned char* pixels, int width, int height);

}  // namespace brdfmap::image_detail
