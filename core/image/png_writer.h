// A PNG encoder for 8-bit RGB images that deflates bands of rows in parallel through zlib. Each
// row is filtered (PNG filter type 1, "Sub": every byte minus the byte of the pixel to its left)
// and deflated at zlib's fastest level with its run-length strategy. The previews and plots of
// brdfmap are smooth shading on a flat background, where Sub turns the background and the slow
// gradients into runs of zeros and small values that run-length deflate compresses well at a
// fraction of the time of the adaptive filters and the default level.
//
// Bands: the rows are cut into bands of about 64 KiB of filtered bytes (the cut depends on the
// width only, never on the thread count). Each band is deflated on its own as a raw deflate
// stream ended by a sync flush (the last one by the end of the stream), as pigz does, and the
// pieces are joined into one zlib stream with one Adler-32 (adler32_combine). The run-length
// strategy only ever refers one byte back, so a band loses nothing by not seeing the one before
// it but its first byte. Worker threads take bands one at a time and both fetch the rows of a
// band (the row source is called concurrently for different rows) and deflate them, so the
// conversion of a render into display codes runs in parallel too. Same pixels, same bytes, on
// any number of threads.
//
// The file holds IHDR (colour type 2, 8 bits, no interlace), an sRGB chunk (rendering intent
// perceptual: the codes are sRGB-encoded), one IDAT and IEND. No time stamp.
#pragma once

#include <cstddef>
#include <functional>
#include <vector>

namespace brdfmap::image_detail {

/// Writes the 3 * width bytes (R, G, B per pixel) of image row `row` (0 = top) into `out`.
/// Called concurrently from the encoder's threads, each call for another row.
using PngRowSource = std::function<void(int row, unsigned char* out)>;

/// PNG bytes of `width` x `height` pixels whose rows `rows` writes, deflated on `threads`
/// threads (0 = std::thread::hardware_concurrency(); never more than there are bands; at most
/// 256). Throws InvalidArgument for a size below 1 or above 65535 or a thread count outside
/// 0..256, std::runtime_error when zlib fails; what `rows` throws propagates.
std::vector<unsigned char> encode_png_rgb8(int width, int height, const PngRowSource& rows,
                                           int threads);

/// PNG bytes of `width` x `height` pixels, 3 bytes (R, G, B) per pixel, rows top to bottom with
/// no padding (`pixels` holds 3 * width * height bytes). Errors as above.
std::vector<unsigned char> encode_png_rgb8(const unsigned char* pixels, int width, int height,
                                           int threads = 1);

/// Rows per deflate band of an image `width` pixels wide (see the file comment).
int png_band_rows(int width);

}  // namespace brdfmap::image_detail
