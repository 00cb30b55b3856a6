# Tests of the exports (core/export) and of the lobe sampler and albedo (core/sampling).
# test_brdf_explorer_eval.cpp runs the BRDF Explorer shaders' math: brdf_explorer_fixtures
# writes the fixture fits' shaders translated to C++ (syntax only) at build time.
add_executable(brdf_explorer_fixtures brdf_explorer_fixtures.cpp)
target_include_directories(brdf_explorer_fixtures PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(brdf_explorer_fixtures PRIVATE brdfmap_core brdfmap_warnings)
set(BRDFMAP_EXPLORER_SHADERS ${CMAKE_CURRENT_BINARY_DIR}/generated/brdf_explorer_shaders.inc)
add_custom_command(OUTPUT ${BRDFMAP_EXPLORER_SHADERS}
  COMMAND ${CMAKE_COMMAND} -E make_directory ${CMAKE_CURRENT_BINARY_DIR}/generated
  COMMAND brdf_explorer_fixtures ${BRDFMAP_EXPLORER_SHADERS}
  DEPENDS brdf_explorer_fixtures
  COMMENT "BRDF Explorer shaders of the test fits, as C++")

brdfmap_add_test(test_export SOURCES test_ggx_approximation.cpp test_merl_round_trip.cpp
                 test_rgl_round_trip.cpp test_renderer_material.cpp
                 test_renderer_parsers.cpp test_renderer_bsdf.cpp
                 test_lobe_sampler.cpp test_white_furnace.cpp
                 LIBS brdfmap_core)
# The BRDF Explorer export: tables read back, shaders compiled by glslangValidator (which
# must be installed: the test fails without it) and their math run as C++. Seconds: fast.
brdfmap_add_test(test_export_brdf_explorer SOURCES test_brdf_explorer.cpp test_brdf_explorer_eval.cpp
                 ${BRDFMAP_EXPLORER_SHADERS} LIBS brdfmap_core LABELS fast)
target_include_directories(test_export_brdf_explorer PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/generated)
