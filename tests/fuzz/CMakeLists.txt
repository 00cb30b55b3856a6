# libFuzzer targets (issue 7): every table reader and the HTTP request-to-fit path.
# Configure a separate build with clang:
#   cmake -S . -B build-fuzz -DCMAKE_CXX_COMPILER=clang++ -DCMAKE_BUILD_TYPE=RelWithDebInfo \
#         -DBRDFMAP_FUZZ=ON -DBRDFMAP_SANITIZE=ON -DBRDFMAP_BUILD_BENCH=OFF
#   cmake --build build-fuzz -j2 --target brdfmap_fuzz
# and run them with tests/fuzz/run_fuzzers.sh (see tests/fuzz/README.md).
option(BRDFMAP_FUZZ "Build the libFuzzer targets (needs clang and libclang-rt-14-dev)" OFF)
if(NOT BRDFMAP_FUZZ)
  return()
endif()
if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
  message(FATAL_ERROR "BRDFMAP_FUZZ=ON needs clang (-DCMAKE_CXX_COMPILER=clang++)")
endif()
# Coverage instrumentation for every project target (they all link brdfmap_warnings); the
# fuzz executables themselves link libFuzzer's main.
target_compile_options(brdfmap_warnings INTERFACE -fsanitize=fuzzer-no-link)

add_custom_target(brdfmap_fuzz)
function(brdfmap_add_fuzzer name)
  cmake_parse_arguments(ARG "" "" "LIBS" ${ARGN})
  add_executable(${name} ${name}.cpp)
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR} ${PROJECT_SOURCE_DIR}/tests)
  target_compile_options(${name} PRIVATE -fsanitize=fuzzer)
  target_link_options(${name} PRIVATE -fsanitize=fuzzer)
  target_link_libraries(${name} PRIVATE ${ARG_LIBS} brdfmap_warnings)
  add_dependencies(brdfmap_fuzz ${name})
endfunction()

brdfmap_add_fuzzer(fuzz_csv LIBS brdfmap_core)
brdfmap_add_fuzzer(fuzz_astm LIBS brdfmap_core)
brdfmap_add_fuzzer(fuzz_utia LIBS brdfmap_core)
brdfmap_add_fuzzer(fuzz_merl LIBS brdfmap_core)
brdfmap_add_fuzzer(fuzz_rgl LIBS brdfmap_core)
brdfmap_add_fuzzer(fuzz_json LIBS brdfmap_json brdfmap_core)
brdfmap_add_fuzzer(fuzz_detect LIBS brdfmap_json brdfmap_core)
if(TARGET brdfmap_service)
  brdfmap_add_fuzzer(fuzz_fit_request LIBS brdfmap_service)
endif()
