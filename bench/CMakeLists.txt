# Benchmarks (issue 6): baselines, the synthetic suite and the bench programs.
# `bash bench/run.sh` builds and runs everything and writes bench/REPORT.md and the plots.

add_library(brdfmap_bench_baselines STATIC
  baselines/baseline_geometry.cpp
  baselines/ggx_baseline.cpp
  baselines/tabulated_ndf_baseline.cpp
)
target_include_directories(brdfmap_bench_baselines PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(brdfmap_bench_baselines PUBLIC brdfmap_core PRIVATE brdfmap_warnings)
