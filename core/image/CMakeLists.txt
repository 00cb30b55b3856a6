# brdfmap_image: image files (PNG, EXR, HDR) and plots through OpenImageIO. The only target that
# links OpenImageIO; the numerical core and its tests never do.
pkg_check_modules(OIIO REQUIRED IMPORTED_TARGET OpenImageIO)
add_library(brdfmap_image STATIC
  image_io.cpp
  plot_canvas.cpp
  plots.cpp
  line_plots.cpp
  comparison_sheet.cpp
  distribution_plot_data.cpp
)
target_include_directories(brdfmap_image PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/..)
target_link_libraries(brdfmap_image PUBLIC brdfmap_core PRIVATE PkgConfig::OIIO brdfmap_warnings)
