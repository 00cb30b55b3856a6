find_package(Catch2 2 REQUIRED)
include(Catch)

add_library(brdfmap_catch_main STATIC catch_main.cpp)
target_link_libraries(brdfmap_catch_main PUBLIC Catch2::Catch2)

set(BRDFMAP_TEST_DATA_DIR ${CMAKE_CURRENT_SOURCE_DIR}/data)

# brdfmap_add_test(NAME SOURCES a.cpp b.cpp LIBS lib1 lib2 [LABELS l1 l2])
# One executable per area; ctest gets one test per TEST_CASE. Labels (ctest -L NAME):
#   fast       seconds in all; `ctest -L fast` is the quick check before a commit (with
#              tests/browser's shader test, which needs Node.js but no npm modules)
#   slow       fits, renders and real daemons (the default)
#   container  slow, and needs root / CAP_SYS_ADMIN (mounts a tmpfs); `ctest -LE container`
#              leaves it out (one label per test: catch_discover_tests mangles label lists)
#   browser    the web viewer in headless Chromium and the MaterialX export checked by
#              MaterialX's own library (tests/browser; needs `npm ci` there)
#   sanitizer  every test of a -DBRDFMAP_SANITIZE=ON build (instead of the labels above)
function(brdfmap_add_test name)
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBS;LABELS" ${ARGN})
  if(NOT ARG_LABELS)
    set(ARG_LABELS slow)
  endif()
  if(BRDFMAP_SANITIZE)
    set(ARG_LABELS sanitizer)
  endif()
  add_executable(${name} ${ARG_SOURCES})
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR} ${PROJECT_SOURCE_DIR}/tests)
  target_compile_definitions(${name} PRIVATE
    BRDFMAP_TEST_DATA_DIR="${BRDFMAP_TEST_DATA_DIR}"
    BRDFMAP_BINARY_DIR="${PROJECT_BINARY_DIR}")
  target_link_libraries(${name} PRIVATE brdfmap_catch_main ${ARG_LIBS} brdfmap_warnings)
  catch_discover_tests(${name} TEST_PREFIX "${name}:" PROPERTIES TIMEOUT 600 LABELS "${ARG_LABELS}")
endfunction()

foreach(area architecture bench math table fit render export server store deploy client hard_cases hostile faults fuzz browser)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${area}/CMakeLists.txt)
    add_subdirectory(${area})
  endif()
endforeach()
