find_package(Catch2 2 REQUIRED)
include(Catch)

add_library(brdfmap_catch_main STATIC catch_main.cpp)
target_link_libraries(brdfmap_catch_main PUBLIC Catch2::Catch2)

set(BRDFMAP_TEST_DATA_DIR ${CMAKE_CURRENT_SOURCE_DIR}/data)

# brdfmap_add_test(NAME SOURCES a.cpp b.cpp LIBS lib1 lib2)
# One executable per area; ctest gets one test per TEST_CASE.
function(brdfmap_add_test name)
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR} ${PROJECT_SOURCE_DIR}/tests)
  target_compile_definitions(${name} PRIVATE
    BRDFMAP_TEST_DATA_DIR="${BRDFMAP_TEST_DATA_DIR}"
    BRDFMAP_BINARY_DIR="${PROJECT_BINARY_DIR}")
  target_link_libraries(${name} PRIVATE brdfmap_catch_main ${ARG_LIBS} brdfmap_warnings)
  catch_discover_tests(${name} TEST_PREFIX "${name}:" PROPERTIES TIMEOUT 600)
endfunction()

foreach(area table fit render export server hard_cases hostile faults fuzz)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${area}/CMakeLists.txt)
    add_subdirectory(${area})
  endif()
endforeach()
