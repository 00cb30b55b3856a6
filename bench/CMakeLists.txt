# Benchmarks (issue 6): baselines, the synthetic suite and the bench programs.
# `bash bench/run.sh` builds and runs everything and writes bench/REPORT.md and bench/plots/.

# Baselines, the suite, scoring, timing and Markdown helpers (no image library).
add_library(brdfmap_bench_common STATIC
  baselines/baseline_geometry.cpp
  baselines/ggx_baseline.cpp
  baselines/tabulated_ndf_baseline.cpp
  baselines/interpolation_baseline.cpp
  baselines/nearest_neighbour_baseline.cpp
  common/bench_support.cpp
  common/peak_rss.cpp
  suite/material_suite.cpp
  suite/scoring.cpp
  suite/suite_runner.cpp
)
target_include_directories(brdfmap_bench_common PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(brdfmap_bench_common PUBLIC brdfmap_core PRIVATE brdfmap_warnings)

# Plots through OpenImageIO (bench only; the core never links it).
pkg_check_modules(BENCH_OIIO REQUIRED IMPORTED_TARGET OpenImageIO)
add_library(brdfmap_bench_plot STATIC plot/scatter_plot.cpp)
target_include_directories(brdfmap_bench_plot PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(brdfmap_bench_plot PRIVATE PkgConfig::BENCH_OIIO brdfmap_warnings)

# brdfmap_add_bench(NAME SOURCES ... LIBS ...): one bench program.
function(brdfmap_add_bench name)
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE brdfmap_bench_common brdfmap_bench_plot ${ARG_LIBS}
                                        brdfmap_warnings)
endfunction()

brdfmap_add_bench(bench_accuracy SOURCES programs/bench_accuracy.cpp)
brdfmap_add_bench(bench_heldout SOURCES programs/bench_heldout.cpp)
brdfmap_add_bench(bench_render SOURCES programs/bench_render.cpp)
brdfmap_add_bench(bench_preview SOURCES programs/bench_preview.cpp LIBS brdfmap_image)
brdfmap_add_bench(bench_tradeoff SOURCES programs/bench_tradeoff.cpp)
brdfmap_add_bench(bench_scaling SOURCES programs/bench_scaling.cpp)
brdfmap_add_bench(bench_export SOURCES programs/bench_export.cpp)

# The service load test needs the JSON/table writers and cpp-httplib; it runs brdfmapd as a
# child process, so it is only built when the daemon is.
if(TARGET brdfmapd)
  pkg_check_modules(BENCH_HTTPLIB REQUIRED IMPORTED_TARGET cpp-httplib)
  find_package(nlohmann_json 3.2 REQUIRED)
  brdfmap_add_bench(bench_service SOURCES programs/bench_service.cpp
                    LIBS brdfmap_json PkgConfig::BENCH_HTTPLIB nlohmann_json::nlohmann_json)
  add_dependencies(bench_service brdfmapd)
endif()

# The real-data section (bench/real/README.md): measured files from $BRDFMAP_REAL_DATA, never
# committed. Fit options are read through the option table of server/json.
add_library(brdfmap_bench_real STATIC
  real/real_files.cpp
  real/real_protocols.cpp
  real/real_scoring.cpp
  real/real_presets.cpp
  real/real_runner.cpp
  real/real_report.cpp
)
target_include_directories(brdfmap_bench_real PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(brdfmap_bench_real PUBLIC brdfmap_bench_common brdfmap_json
                                         PRIVATE brdfmap_warnings)
find_package(Threads REQUIRED)
brdfmap_add_bench(bench_real SOURCES programs/bench_real.cpp LIBS brdfmap_bench_real Threads::Threads)
