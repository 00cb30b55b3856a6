// Internal to brdfmap_image: OpenImageIO plumbing shared by the image writers and the plots.
// Not part of the public API (public headers never mention OpenImageIO types).
#pragma once

#include <OpenImageIO/imagebuf.h>

#include <string>
#include <vector>

#include "image/image_io.h"

namespace brdfmap::image_detail {

/// Encodes `buffer` in the format named by `format_extension` ("png", "exr") into memory,
/// storing pixels as `pixel_type`. Throws std::runtime_error with OpenImageIO's message.
std::vector<unsigned char> encode_buffer(const OIIO::ImageBuf& buffer,
                                         const std::string& format_extension,
                                         OIIO::TypeDesc pixel_type);

/// A render in display space: 3 float channels holding the 8-bit sRGB codes / 255 of the PNG
/// rule in image_io.h (holes as checkerboard, background grey).
OIIO::ImageBuf render_to_display(const RenderImage& image, const PngOptions& options);

}  // namespace brdfmap::image_detail
