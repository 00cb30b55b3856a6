# Pure numerics: brdfmap_core only (no OpenImageIO).
brdfmap_add_test(test_render SOURCES test_sphere_renderer.cpp test_environment_lights.cpp
                 test_distribution_view.cpp test_measured_holes.cpp
                 test_fitted_render.cpp test_render_fast_path.cpp
                 LIBS brdfmap_core)

# Image files and plots: brdfmap_image, plus OpenImageIO itself to read the files back.
pkg_check_modules(OIIO_TESTS REQUIRED IMPORTED_TARGET OpenImageIO)
brdfmap_add_test(test_render_image SOURCES test_image_io.cpp test_plots.cpp
                 LIBS brdfmap_image PkgConfig::OIIO_TESTS LABELS fast)

# The image plug-in loaded on demand and the PNG encoder, without OpenImageIO in the test itself.
brdfmap_add_test(test_image_plugin SOURCES test_image_plugin.cpp
                 LIBS brdfmap_image ZLIB::ZLIB LABELS fast)

# The render and plot commands as real processes (fit.json written through brdfmap_json).
brdfmap_add_test(test_render_cli SOURCES test_render_cli.cpp
                 LIBS brdfmap_json PkgConfig::OIIO_TESTS)
add_dependencies(test_render_cli brdfmap)
