# The committed benchmark results (bench/results/*.csv) read as CSV: one field per header
# column in every row, so a spreadsheet or pandas gets the columns the header names.
find_package(Python3 REQUIRED COMPONENTS Interpreter)
add_test(NAME bench_results_csv
         COMMAND Python3::Interpreter ${CMAKE_CURRENT_SOURCE_DIR}/check_results.py ${PROJECT_SOURCE_DIR}/bench/results)
set_tests_properties(bench_results_csv PROPERTIES LABELS fast)

# The real-data section's scores, splits and baselines on tables the test builds (bench/real).
if(BRDFMAP_BUILD_BENCH)
  brdfmap_add_test(test_bench_real SOURCES test_real_bench.cpp LIBS brdfmap_bench_real LABELS fast)
endif()
