# brdfmap_image: image files (PNG, EXR, HDR) and plots. Two parts:
#   * brdfmap_image_oiio, a plug-in (a shared library opened with dlopen on first use,
#     image_backend.h): everything that needs OpenImageIO, the only code that links it;
#   * brdfmap_image, the static library the executables link: PNG previews (zlib), file
#     writing, the plug-in's loader and the public functions that call into it.
# A command that reads or writes no EXR, environment map or plot never loads OpenImageIO.
pkg_check_modules(OIIO REQUIRED IMPORTED_TARGET OpenImageIO)

# Sources without an image library that both parts compile (each its own copy).
set(BRDFMAP_IMAGE_COMMON_SOURCES display_pixels.cpp png_writer.cpp plot_inputs.cpp)

add_library(brdfmap_image_oiio MODULE
  oiio_backend.cpp
  oiio_image_io.cpp
  plot_canvas.cpp
  plots.cpp
  line_plots.cpp
  comparison_sheet.cpp
  ${BRDFMAP_IMAGE_COMMON_SOURCES}
)
target_include_directories(brdfmap_image_oiio PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/..)
target_compile_definitions(brdfmap_image_oiio PRIVATE BRDFMAP_IMAGE_VERSION="${PROJECT_VERSION}")
# Only the entry point is exported; the copies of brdfmap code inside stay private to it.
set_target_properties(brdfmap_image_oiio PROPERTIES CXX_VISIBILITY_PRESET hidden
                                                    VISIBILITY_INLINES_HIDDEN ON)
target_link_libraries(brdfmap_image_oiio PRIVATE PkgConfig::OIIO ZLIB::ZLIB Eigen3::Eigen
                                                 brdfmap_warnings)
# Every symbol resolved at link time, so a missing one is a build error and not a dlopen
# failure. Not under the sanitizers or libFuzzer: clang leaves their runtime symbols to the
# executable.
if(NOT BRDFMAP_SANITIZE AND NOT BRDFMAP_FUZZ)
  target_link_options(brdfmap_image_oiio PRIVATE -Wl,--no-undefined)
endif()
install(TARGETS brdfmap_image_oiio LIBRARY DESTINATION lib/brdfmap)

add_library(brdfmap_image STATIC
  image_io.cpp
  render_png.cpp
  image_backend.cpp
  distribution_plot_data.cpp
  ${BRDFMAP_IMAGE_COMMON_SOURCES}
)
target_include_directories(brdfmap_image PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/..)
target_compile_definitions(brdfmap_image
  PUBLIC BRDFMAP_IMAGE_VERSION="${PROJECT_VERSION}"
  PRIVATE BRDFMAP_IMAGE_PLUGIN_BUILD_PATH="$<TARGET_FILE:brdfmap_image_oiio>")
target_link_libraries(brdfmap_image PUBLIC brdfmap_core
                                    PRIVATE ZLIB::ZLIB ${CMAKE_DL_LIBS} brdfmap_warnings)
# Whatever links brdfmap_image gets the plug-in built too.
add_dependencies(brdfmap_image brdfmap_image_oiio)
