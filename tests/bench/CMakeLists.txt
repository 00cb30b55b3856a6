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

# Without the real files bench_real says where to get them, writes a "not measured" section and
# exits 0 (CI never fails for lack of data): once with the variable unset, once with a folder
# that does not hold the files.
if(BRDFMAP_BUILD_BENCH)
  set(_real_out ${CMAKE_CURRENT_BINARY_DIR}/bench_real_without_data)
  add_test(NAME bench_real_without_data
           COMMAND sh -c "rm -rf '${_real_out}' && mkdir -p '${_real_out}' && \
env -u BRDFMAP_REAL_DATA '$<TARGET_FILE:bench_real>' --fragments '${_real_out}' 2>'${_real_out}/unset.log' && \
grep -q 'not measured' '${_real_out}/real.md' && grep -q 'Mixing_Paint' '${_real_out}/unset.log' && \
'$<TARGET_FILE:bench_real>' --data '${_real_out}' --files garnet_red 2>'${_real_out}/empty.log' && \
grep -q 'garnet_red.astm' '${_real_out}/empty.log'")
  set_tests_properties(bench_real_without_data PROPERTIES LABELS fast)
endif()
