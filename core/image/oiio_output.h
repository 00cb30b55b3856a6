// Internal to the image plug-in (image_backend.h): OpenImageIO plumbing shared by the image
// writers and the plots, and the plug-in's implementations of the functions of image_io.h and
// plots.h that need OpenImageIO. Public headers never mention OpenImageIO types.
#pragma once

#include <OpenImageIO/imagebuf.h>

#include <string>
#include <vector>

#include "image/image_io.h"
#include "image/plots.h"

namespace brdfmap::image_detail {

/// Encodes `buffer` in the format named by `format_extension` ("exr") into memory, storing
/// pixels as `pixel_type`. Throws std::runtime_error with OpenImageIO's message.
std::vector<unsigned char> encode_buffer(const OIIO::ImageBuf& buffer,
                                         const std::string& format_extension,
                                         OIIO::TypeDesc pixel_type);

/// A render in display space: 3 float channels holding the 8-bit sRGB codes / 255 of the PNG
/// rule in image_io.h (holes as checkerboard, background grey).
OIIO::ImageBuf render_to_display(const RenderImage& image, const PngOptions& options);

}  // namespace brdfmap::image_detail

/// The plug-in's implementations; each is documented at its namesake in image_io.h / plots.h.
namespace brdfmap::oiio {

std::vector<unsigned char> encode_exr(const RenderImage& image);
LatLongImage read_environment_map(const std::string& path);
std::vector<unsigned char> plot_distribution_png(const DistributionPlotData& data,
                                                 const PlotStyle& style);
std::vector<unsigned char> plot_lines_png(const std::vector<LinePlot>& panels,
                                          const PlotStyle& style);
std::vector<LinePlot> distribution_slices(const DistributionPlotData& data,
                                          const std::vector<double>& phi_h_values,
                                          const std::vector<double>& theta_h_values);
std::vector<unsigned char> comparison_sheet_png(const std::vector<ComparisonRow>& rows,
                                                const PngOptions& png, const PlotStyle& style);

}  // namespace brdfmap::oiio
