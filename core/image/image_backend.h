// Internal to brdfmap_image: the image plug-in. Everything that needs OpenImageIO (EXR files,
// environment maps, the plots with their text) lives in a shared library of its own,
// libbrdfmap_image_oiio.so, opened with dlopen the first time one of those functions is called.
// A command that touches no such image (`--version`, `info`, `fit`, `eval`, `convert`, a PNG
// preview) never loads OpenImageIO and its ~260 libraries, so it starts in milliseconds.
//
// Where the plug-in is looked for, in this order (the first that loads is used):
//   1. the path in the environment variable BRDFMAP_IMAGE_PLUGIN, when it is set (then only it);
//   2. <directory of the executable>/../lib/brdfmap/libbrdfmap_image_oiio.so, the installed
//      layout (`cmake --install`, the container image: /usr/local/bin and /usr/local/lib/brdfmap);
//   3. the plug-in of the build tree the executable was built in.
// When none loads, the call throws std::runtime_error listing each path tried and why it failed.
//
// The plug-in and the executable must come from the same build: the plug-in's entry point
// returns an ImageBackend whose `layout` string (project version and the sizes of every type
// passed across) is compared with the executable's; a mismatch is the same clear error.
#pragma once

#include <string>
#include <vector>

#include "image/image_io.h"
#include "image/plots.h"

namespace brdfmap::image_detail {

/// The functions of the plug-in (plain function pointers: one C entry point returns them).
struct ImageBackend {
  const char* layout;  ///< image_backend_layout() of the plug-in's build
  std::vector<unsigned char> (*encode_exr)(const RenderImage& image);
  LatLongImage (*read_environment_map)(const std::string& path);
  std::vector<unsigned char> (*plot_distribution_png)(const DistributionPlotData& data,
                                                      const PlotStyle& style);
  std::vector<unsigned char> (*plot_lines_png)(const std::vector<LinePlot>& panels,
                                               const PlotStyle& style);
  std::vector<LinePlot> (*distribution_slices)(const DistributionPlotData& data,
                                               const std::vector<double>& phi_h_values,
                                               const std::vector<double>& theta_h_values);
  std::vector<unsigned char> (*comparison_sheet_png)(const std::vector<ComparisonRow>& rows,
                                                     const PngOptions& png, const PlotStyle& style);
};

/// Name of the C entry point the plug-in exports: `const ImageBackend* NAME()`.
constexpr const char* kImageBackendEntry = "brdfmap_image_backend_v1";

/// File name of the plug-in.
constexpr const char* kImageBackendFile = "libbrdfmap_image_oiio.so";

/// Project version and the sizes of the types passed across, e.g. "0.1.0/48/72/..."
/// (inline, so the plug-in and the executable each compute their own).
inline std::string image_backend_layout() {
  return std::string(BRDFMAP_IMAGE_VERSION) + "/" + std::to_string(sizeof(ImageBackend)) + "/" +
         std::to_string(sizeof(RenderImage)) + "/" + std::to_string(sizeof(LatLongImage)) + "/" +
         std::to_string(sizeof(PngOptions)) + "/" + std::to_string(sizeof(PlotStyle)) + "/" +
         std::to_string(sizeof(HeatMapGrid)) + "/" + std::to_string(sizeof(DistributionPlotData)) +
         "/" + std::to_string(sizeof(PlotCurve)) + "/" + std::to_string(sizeof(LinePlot)) + "/" +
         std::to_string(sizeof(ComparisonRow));
}

/// The plug-in, loaded on the first call (thread-safe); throws std::runtime_error as above.
/// A failed load is tried again on the next call.
const ImageBackend& image_backend();

/// True when the plug-in is loaded in this process (it is never unloaded).
bool image_backend_loaded();

}  // namespace brdfmap::image_detail
