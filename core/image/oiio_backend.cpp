// The entry point of the image plug-in (image_backend.h): the only symbol it exports.
#include "image/image_backend.h"
#include "image/oiio_output.h"

namespace {

const brdfmap::image_detail::ImageBackend* make_backend() {
  // The layout string lives as long as the process: the plug-in is never unloaded.
  static const std::string layout = brdfmap::image_detail::image_backend_layout();
  static const brdfmap::image_detail::ImageBackend backend{
      layout.c_str(),
      &brdfmap::oiio::encode_exr,
      &brdfmap::oiio::read_environment_map,
      &brdfmap::oiio::plot_distribution_png,
      &brdfmap::oiio::plot_lines_png,
      &brdfmap::oiio::distribution_slices,
      &brdfmap::oiio::comparison_sheet_png,
  };
  return &backend;
}

}  // namespace

extern "C" __attribute__((visibility("default"))) const brdfmap::image_detail::ImageBackend*
brdfmap_image_backend_v1() {
  return make_backend();
}
