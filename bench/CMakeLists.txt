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

# dj_brdf as a peer (issue 29): compiled from a checkout named by BRDFMAP_DJ_BRDF (a directory
# holding dj_brdf.h, e.g. a clone of jdupuy/dj_brdf), never copied into this repository.
# Without it bench_djbrdf is not built and bench/run.sh reports the section as skipped.
set(BRDFMAP_DJ_BRDF "$ENV{BRDFMAP_DJ_BRDF}" CACHE PATH
    "dj_brdf checkout (the directory of dj_brdf.h) for bench_djbrdf; empty = not built")
if(BRDFMAP_DJ_BRDF)
  if(NOT EXISTS "${BRDFMAP_DJ_BRDF}/dj_brdf.h")
    message(FATAL_ERROR "BRDFMAP_DJ_BRDF=${BRDFMAP_DJ_BRDF}: no dj_brdf.h there")
  endif()
  add_library(brdfmap_bench_djbrdf STATIC baselines/dj_brdf_peer.cpp)
  target_include_directories(brdfmap_bench_djbrdf PRIVATE "${BRDFMAP_DJ_BRDF}")
  target_link_libraries(brdfmap_bench_djbrdf PUBLIC brdfmap_bench_common)
  # Why no brdfmap_warnings: the file compiles dj_brdf's implementation, whose warnings are not
  # this project's to fix.
  target_compile_options(brdfmap_bench_djbrdf PRIVATE -w)
  brdfmap_add_bench(bench_djbrdf SOURCES programs/bench_djbrdf.cpp LIBS brdfmap_bench_djbrdf)
endif()

# The service load test needs the JSON/table writers and cpp-httplib; it runs brdfmapd as a
# child process, so it is only built when the daemon is.
if(TARGET brdfmapd)
  pkg_check_modules(BENCH_HTTPLIB REQUIRED IMPORTED_TARGET cpp-httplib)
  find_package(nlohmann_json 3.2 REQUIRED)
  # --postgres starts its own throw-away PostgreSQL cluster with the tests' helper
  # (tests/store/postgres_server.h: initdb + pg_ctl into a temporary folder).
  brdfmap_add_bench(bench_service SOURCES programs/bench_service.cpp
                    ${PROJECT_SOURCE_DIR}/tests/store/postgres_server.cpp
                    LIBS brdfmap_json PkgConfig::BENCH_HTTPLIB nlohmann_json::nlohmann_json
                         PkgConfig::LIBPQ)
  target_include_directories(bench_service PRIVATE ${PROJECT_SOURCE_DIR}/tests)
  add_dependencies(bench_service brdfmapd)
  # Start-up and I/O of the CLI and the service as whole processes (issue 29).
  brdfmap_add_bench(bench_startup SOURCES programs/bench_startup.cpp common/process_run.cpp
                    LIBS brdfmap_json PkgConfig::BENCH_HTTPLIB nlohmann_json::nlohmann_json)
  add_dependencies(bench_startup brdfmap brdfmapd)
endif()

# The real-data section (bench/real/README.md): measured files from $BRDFMAP_REAL_DATA, never
# committed. Fit options are read through the option table of server/json.
add_library(brdfmap_bench_real STATIC
  real/real_files.cpp
  real/real_protocols.cpp
  real/real_scoring.cpp
  real/real_mirror_floor.cpp
  real/real_ring_reference.cpp
  real/real_presets.cpp
  real/real_runner.cpp
  real/real_report.cpp
)
target_include_directories(brdfmap_bench_real PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(brdfmap_bench_real PUBLIC brdfmap_bench_common brdfmap_json
                                         PRIVATE brdfmap_warnings)
find_package(Threads REQUIRED)
brdfmap_add_bench(bench_real SOURCES programs/bench_real.cpp LIBS brdfmap_bench_real Threads::Threads)
