pkg_check_modules(OIIO REQUIRED IMPORTED_TARGET OpenImageIO)
add_library(brdfmap_image STATIC
  image_io.cpp
)
target_include_directories(brdfmap_image PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/..)
target_link_libraries(brdfmap_image PUBLIC brdfmap_core PRIVATE PkgConfig::OIIO brdfmap_warnings)
