# brdfmap_core: all numerics. Depends on Eigen and the standard library only: no HTTP, JSON,
# images or logging. Each sub-folder lists its own sources.
set(BRDFMAP_CORE_SOURCES)
foreach(part math table formats synth model fit render sampling export)
  include(${CMAKE_CURRENT_SOURCE_DIR}/${part}/sources.cmake)
endforeach()
list(TRANSFORM BRDFMAP_CORE_SOURCES PREPEND ${CMAKE_CURRENT_SOURCE_DIR}/)

add_library(brdfmap_core STATIC ${BRDFMAP_CORE_SOURCES})
target_include_directories(brdfmap_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(brdfmap_core PUBLIC Eigen3::Eigen Threads::Threads
                                   PRIVATE brdfmap_warnings)
# Why: no numerics code reads errno after a math call, and with errno off sqrt compiles to the
# instruction alone (no branch and libm call for a negative argument) in the hot loops of the
# density, the shadowing lookup and the renderer.
target_compile_options(brdfmap_core PRIVATE -fno-math-errno)

# brdfmap_image: image files (PNG, EXR, HDR) and plots through OpenImageIO. Kept apart so the
# numerical core and its tests never link OpenImageIO.
add_subdirectory(image)
