# Pure numerics: brdfmap_core only (no OpenImageIO).
brdfmap_add_test(test_render SOURCES test_sphere_renderer.cpp test_environment_lights.cpp
                 LIBS brdfmap_core)
